name: x
network:
  roads:
    - {id: a, start: {x: 0, y: 0}, heading_deg: 0, lanes: 2, segments: [{straight: 50}]}
ego: {start: {x: 1, y: 0}, goal: {x: 40, y: 0}}
