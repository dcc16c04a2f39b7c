#include "view/replay.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/output.hpp"
#include "view/render.hpp"

namespace interplay::app {

namespace {

// Centimetres / milliradians as integers: compact and exact enough for drawing.
int cm(double v) { return static_cast<int>(std::lround(v * 100.0)); }
int mrad(double v) { return static_cast<int>(std::lround(v * 1000.0)); }

nlohmann::json line(const std::vector<sim::Vec2>& pts) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& p : pts) {
    a.push_back(cm(p.x));
    a.push_back(cm(p.y));
  }
  return a;
}

nlohmann::json road(const sim::Scenario& sc) {
  nlohmann::json lanes = nlohmann::json::array();
  for (const sim::Lane& l : sc.graph.lanes()) {
    const double half = 0.5 * l.width_m;
    nlohmann::json j;
    j["c"] = l.is_connector();
    j["name"] = l.name;
    j["left"] = line(lane_offset_line(l, half, 0, l.length_m(), 0.03));
    j["right"] = line(lane_offset_line(l, -half, 0, l.length_m(), 0.03));
    j["centre"] = line(lane_offset_line(l, 0.0, 0, l.length_m()));
    j["outer_left"] = l.left == sim::kNoLane;
    j["outer_right"] = l.right == sim::kNoLane;
    lanes.push_back(j);
  }
  return {{"lanes", lanes}, {"goal", {cm(sc.ego.goal.x), cm(sc.ego.goal.y)}}, {"goal_radius", cm(sc.ego.goal_radius_m)}};
}

nlohmann::json run_json(const sim::Scenario& sc, const ReplayRun& r) {
  const sim::EpisodeLog& log = r.log;
  const std::size_t first = log.ego_first_frame >= 0 ? static_cast<std::size_t>(log.ego_first_frame) : 0;
  nlohmann::json frames = nlohmann::json::array(), sizes = nlohmann::json::object(), events = nlohmann::json::array();
  sim::LaneId prev_lane = sim::kNoLane;
  bool in_junction = false;
  for (std::size_t k = first; k < log.frames.size(); ++k) {
    nlohmann::json f = nlohmann::json::array();
    for (const sim::AgentState& a : log.frames[k].agents) {
      f.push_back({a.id, cm(a.pose.position.x), cm(a.pose.position.y), mrad(a.pose.heading_rad), static_cast<int>(std::lround(a.speed_mps * 10.0))});
      const std::string id = std::to_string(a.id);
      if (!sizes.contains(id)) sizes[id] = {cm(a.length_m), cm(a.width_m), a.is_ego};
      if (!a.is_ego) continue;
      const long t = static_cast<long>(k - first);
      if (a.lane != sim::kNoLane && prev_lane != sim::kNoLane && a.lane != prev_lane) {
        const sim::Lane& l = sc.graph.lane(a.lane);
        const sim::Lane& p = sc.graph.lane(prev_lane);
        if (l.is_connector() && !in_junction) events.push_back({t, "junction", "enters " + l.name});
        else if (!l.is_connector() && !p.is_connector() && (p.left == a.lane || p.right == a.lane))
          events.push_back({t, "lane", "lane change to " + l.name});
      }
      if (a.lane != sim::kNoLane) {
        in_junction = sc.graph.lane(a.lane).is_connector();
        prev_lane = a.lane;
      }
    }
    frames.push_back(f);
  }
  events.push_back({static_cast<long>(frames.size()) - 1, sim::to_string(log.outcome), sim::to_string(log.outcome)});
  nlohmann::json plans = nlohmann::json::array();
  for (const PlanTrace& t : r.traces) {
    nlohmann::json p;
    p["f"] = static_cast<long>(t.frame) - static_cast<long>(first);
    nlohmann::json cands = nlohmann::json::array();
    for (const auto& c : t.candidates) cands.push_back(line(c));
    p["cands"] = cands;
    int chosen = -1;
    for (std::size_t k = 0; k < t.candidates.size(); ++k)
      if (t.candidates[k] == t.chosen) chosen = static_cast<int>(k);
    p["chosen"] = chosen;
    nlohmann::json preds = nlohmann::json::array();
    for (std::size_t a = 0; a < t.predictions.size(); ++a)
      preds.push_back({{"id", a < t.predicted_ids.size() ? t.predicted_ids[a] : -1}, {"line", line(t.predictions[a])}});
    p["preds"] = preds;
    nlohmann::json costs = nlohmann::json::array();
    for (const planner::CostBreakdown& b : t.costs)
      costs.push_back({b.target, b.speed, b.jerk, b.lateral_accel, b.distance_to_agents, b.time_to_collision, b.collision, b.total});
    p["costs"] = costs;
    p["explored"] = t.explored;
    p["emergency"] = t.emergency;
    plans.push_back(p);
  }
  return {{"label", r.label}, {"seed", log.seed}, {"outcome", sim::to_string(log.outcome)}, {"dt", 0.1},
          {"frames", frames}, {"sizes", sizes}, {"plans", plans}, {"events", events}};
}

// The page: a canvas per run, one timeline, a cost panel. Plain ES2017, no libraries.
constexpr const char* kPage = R"HTML(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>interplay replay</title>
<style>
body{margin:0;font:13px/1.4 "DejaVu Sans",sans-serif;background:#f3f3ee;color:#222}
header{padding:8px 12px;background:#2f3b45;color:#fff}header b{font-size:15px}
#views{display:flex;flex-wrap:wrap;gap:8px;padding:8px}
.view{background:#fff;border:1px solid #ccc}.view h3{margin:0;padding:4px 8px;font-size:13px;background:#e8e8e2}
canvas{display:block;cursor:crosshair}
#controls{padding:6px 12px;display:flex;align-items:center;gap:10px;flex-wrap:wrap}
#timeline{position:relative;flex:1;min-width:300px;height:34px}
#timeline input{width:100%;margin:0}
#marks{position:absolute;left:0;right:0;top:20px;height:14px}
.mark{position:absolute;top:0;width:3px;height:12px;border-radius:1px}
#panel{margin:0 12px 12px;padding:8px;background:#fff;border:1px solid #ccc;min-height:40px}
#panel table{border-collapse:collapse}#panel td,#panel th{padding:2px 8px;text-align:right;border-bottom:1px solid #eee}
#panel th:first-child,#panel td:first-child{text-align:left}
.legend span{display:inline-block;width:14px;height:4px;margin:0 4px 2px 10px;vertical-align:middle}
</style></head><body>
<header><b id="title">interplay replay</b> <span id="sub"></span>
<span class="legend"><span style="background:#d62728"></span>chosen plan<span style="background:#aaa"></span>candidates<span style="background:#ff8c1a"></span>predictions<span style="background:#1f77b4"></span>ego trail</span></header>
<div id="controls"><button id="play">&#9654; play</button>
<select id="speed"><option value="0.25">0.25x</option><option value="0.5">0.5x</option><option value="1" selected>1x</option><option value="2">2x</option><option value="4">4x</option></select>
<button id="prev">&#9664; step</button><button id="next">step &#9654;</button>
<span id="clock">t = 0.0 s</span>
<div id="timeline"><input id="scrub" type="range" min="0" max="0" value="0"><div id="marks"></div></div></div>
<div id="views"></div>
<div id="panel">Hover or click a candidate trajectory to see its cost.</div>
<pre id="selftest" style="display:none"></pre>
<script id="data" type="application/json">@DATA@</script>
<script>
"use strict";
const errors=[];window.addEventListener("error",e=>errors.push(String(e.message)));
const D=JSON.parse(document.getElementById("data").textContent);
const FEATURES=["target","speed","jerk","lateral accel","distance to agents","time to collision","collision"];
const W=D.weights;
let frame=0,playing=false,speed=1,last=0,acc=0,selected=null;
const maxFrame=Math.max(...D.runs.map(r=>r.frames.length))-1;
const scrub=document.getElementById("scrub");scrub.max=maxFrame;
document.getElementById("title").textContent="interplay replay: "+D.scenario;
document.getElementById("sub").textContent=" seed "+D.runs[0].seed+" - "+D.runs.map(r=>r.label+": "+r.outcome).join(", ");
// World bounds from the road.
let xs=[],ys=[];for(const l of D.road.lanes)for(const k of ["left","right"])for(let i=0;i<l[k].length;i+=2){xs.push(l[k][i]/100);ys.push(l[k][i+1]/100);}
const B={x0:Math.min(...xs)-5,x1:Math.max(...xs)+5,y0:Math.min(...ys)-5,y1:Math.max(...ys)+5};
const cols=D.runs.length>1?2:1,availW=Math.max(480,(window.innerWidth-40)/cols);
const scale=Math.min(availW/(B.x1-B.x0),(D.runs.length>1?520:700)/(B.y1-B.y0));
const CW=Math.round((B.x1-B.x0)*scale),CH=Math.round((B.y1-B.y0)*scale);
const px=(x,y)=>[(x-B.x0)*scale,(B.y1-y)*scale];
function poly(ctx,arr,close){ctx.beginPath();for(let i=0;i<arr.length;i+=2){const p=px(arr[i]/100,arr[i+1]/100);i?ctx.lineTo(p[0],p[1]):ctx.moveTo(p[0],p[1]);}if(close)ctx.closePath();}
// The road once per view, into an offscreen canvas.
function roadLayer(){const c=document.createElement("canvas");c.width=CW;c.height=CH;const x=c.getContext("2d");
x.fillStyle="#f3f3ee";x.fillRect(0,0,CW,CH);
for(const pass of [false,true])for(const l of D.road.lanes){if(l.c!==pass)continue;const s=l.left.concat(rev(l.right));poly(x,s,true);x.fillStyle=l.c?"#6b6e76":"#5d5f66";x.fill();}
x.lineWidth=Math.max(1,0.12*scale);
for(const l of D.road.lanes){if(l.c)continue;x.strokeStyle="#f2f2f2";
x.setLineDash(l.outer_left?[]:[3*scale,3*scale]);poly(x,l.left,false);x.stroke();
x.setLineDash(l.outer_right?[]:[3*scale,3*scale]);poly(x,l.right,false);x.stroke();}
x.setLineDash([]);const g=px(D.road.goal[0]/100,D.road.goal[1]/100);x.beginPath();x.arc(g[0],g[1],D.road.goal_radius/100*scale,0,7);x.fillStyle="rgba(214,39,40,.25)";x.fill();x.strokeStyle="#d62728";x.stroke();
return c;}
function rev(a){const o=[];for(let i=a.length-2;i>=0;i-=2)o.push(a[i],a[i+1]);return o;}
const views=D.runs.map((run,ri)=>{const div=document.createElement("div");div.className="view";
const h=document.createElement("h3");h.textContent=run.label+" - "+run.outcome;div.appendChild(h);
const c=document.createElement("canvas");c.width=CW;c.height=CH;div.appendChild(c);document.getElementById("views").appendChild(div);
c.addEventListener("mousemove",e=>pick(ri,e,false));c.addEventListener("click",e=>pick(ri,e,true));
return {run,canvas:c,ctx:c.getContext("2d"),road:roadLayer()};});
// The planning cycle in force at a frame.
function planAt(run,f){let p=null;for(const q of run.plans){if(q.f<=f)p=q;else break;}return p;}
function draw(){for(const v of views){const x=v.ctx,run=v.run,f=Math.min(frame,run.frames.length-1);x.drawImage(v.road,0,0);
const p=planAt(run,f);
if(p){x.lineWidth=1;x.strokeStyle="rgba(150,150,150,.8)";p.cands.forEach((c,k)=>{if(k===p.chosen)return;poly(x,c,false);x.stroke();});
if(selected&&selected.run===v.run&&selected.plan===p){x.lineWidth=3;x.strokeStyle="#2ca02c";poly(x,p.cands[selected.k],false);x.stroke();}
x.setLineDash([4,3]);x.lineWidth=2;x.strokeStyle="#ff8c1a";for(const q of p.preds){poly(x,q.line,false);x.stroke();}x.setLineDash([]);
if(p.chosen>=0){x.lineWidth=2.5;x.strokeStyle="#d62728";poly(x,p.cands[p.chosen],false);x.stroke();}}
// Ego trail.
x.beginPath();x.lineWidth=2;x.strokeStyle="#1f77b4";let started=false;
for(let k=0;k<=f;k++){const e=run.frames[k].find(a=>run.sizes[a[0]][2]);if(!e)continue;const q=px(e[1]/100,e[2]/100);started?x.lineTo(q[0],q[1]):x.moveTo(q[0],q[1]);started=true;}x.stroke();
x.font="11px sans-serif";
for(const a of run.frames[f]){const s=run.sizes[a[0]],L=s[0]/100,Wd=s[1]/100,h=a[3]/1000,q=px(a[1]/100,a[2]/100);
x.save();x.translate(q[0],q[1]);x.rotate(-h);x.fillStyle=s[2]?"#d62728":"#ff9f1c";x.strokeStyle="#333";x.lineWidth=1;
x.fillRect(-L/2*scale,-Wd/2*scale,L*scale,Wd*scale);x.strokeRect(-L/2*scale,-Wd/2*scale,L*scale,Wd*scale);x.restore();
x.fillStyle="#111";x.fillText((s[2]?"ego":a[0])+" "+(a[4]/10).toFixed(1)+" m/s",q[0]+6,q[1]-6);}
}
scrub.value=frame;document.getElementById("clock").textContent="t = "+(frame*0.1).toFixed(1)+" s (step "+frame+" / "+maxFrame+")";}
// Timeline marks: events, and planning cycles that explored or braked.
const marks=document.getElementById("marks");const colour={collision:"#d62728",reached_goal:"#2ca02c",off_road:"#9467bd",timeout:"#7f7f7f",lane:"#1f77b4",junction:"#ff7f0e"};
D.runs.forEach(run=>run.events.forEach(ev=>{const m=document.createElement("div");m.className="mark";m.style.left=(100*ev[0]/Math.max(1,maxFrame))+"%";m.style.background=colour[ev[1]]||"#333";m.title=run.label+": "+ev[2]+" at "+(ev[0]*0.1).toFixed(1)+" s";marks.appendChild(m);}));
function costTable(run,p,k){const c=p.costs[k];if(!c)return "no cost for this candidate";
let h="<b>"+run.label+"</b>, plan at t = "+(p.f*0.1).toFixed(1)+" s, candidate "+k+(k===p.chosen?" (chosen)":"")+(p.explored?" - exploring (safety terms off)":"")+"<table><tr><th>feature</th><th>raw</th><th>weight</th><th>weighted</th></tr>";
const w=[W.target,W.speed,W.jerk,W.lateral_accel,W.distance_to_agents,W.time_to_collision,W.collision];
for(let i=0;i<7;i++)h+="<tr><td>"+FEATURES[i]+"</td><td>"+c[i].toFixed(4)+"</td><td>"+w[i]+"</td><td>"+(c[i]*w[i]).toFixed(4)+"</td></tr>";
return h+"<tr><td><b>total</b></td><td></td><td></td><td><b>"+c[7].toFixed(4)+"</b></td></tr></table>";}
function pick(ri,e,click){const v=views[ri],r=v.canvas.getBoundingClientRect(),mx=e.clientX-r.left,my=e.clientY-r.top;const p=planAt(v.run,Math.min(frame,v.run.frames.length-1));if(!p)return;
let best=-1,bd=8;p.cands.forEach((c,k)=>{for(let i=0;i<c.length;i+=2){const q=px(c[i]/100,c[i+1]/100);const d=Math.hypot(q[0]-mx,q[1]-my);if(d<bd){bd=d;best=k;}}});
if(best<0){if(click){selected=null;draw();}return;}
if(click||!selected){document.getElementById("panel").innerHTML=costTable(v.run,p,best);}if(click)selected={run:v.run,plan:p,k:best};draw();}
function setFrame(f){frame=Math.max(0,Math.min(maxFrame,f));draw();}
scrub.addEventListener("input",()=>setFrame(+scrub.value));
document.getElementById("speed").addEventListener("change",e=>speed=+e.target.value);
const playBtn=document.getElementById("play");function toggle(){playing=!playing;playBtn.innerHTML=playing?"&#10074;&#10074; pause":"&#9654; play";last=performance.now();acc=0;if(playing)requestAnimationFrame(tick);}
playBtn.addEventListener("click",toggle);document.getElementById("prev").addEventListener("click",()=>setFrame(frame-1));document.getElementById("next").addEventListener("click",()=>setFrame(frame+1));
document.addEventListener("keydown",e=>{if(e.key===" "){e.preventDefault();toggle();}else if(e.key==="ArrowRight")setFrame(frame+(e.shiftKey?10:1));else if(e.key==="ArrowLeft")setFrame(frame-(e.shiftKey?10:1));});
function tick(t){if(!playing)return;acc+=(t-last)/1000*speed;last=t;const steps=Math.floor(acc/0.1);if(steps>0){acc-=steps*0.1;setFrame(frame+steps);if(frame>=maxFrame){toggle();return;}}requestAnimationFrame(tick);}
{const m=/frame=(\d+)/.exec(location.hash);if(m)frame=Math.min(maxFrame,+m[1]);}
draw();
// Self-test (#selftest, for the headless browser test): the drawn frame changes when stepping,
// the cost panel shows the log's numbers, no script error.
if(location.hash==="#selftest"){const hash=()=>{const d=views[0].ctx.getImageData(0,0,CW,CH).data;let h=0;for(let i=0;i<d.length;i+=4)h=(h*31+d[i]+2*d[i+1]+3*d[i+2])%1000000007;return h;};
const h0=hash();setFrame(Math.floor(maxFrame/2));const h1=hash();setFrame(Math.floor(maxFrame/2));const h2=hash();
const run=D.runs[0],p=run.plans.length?run.plans[0]:null;let panel="",expected="";
if(p){setFrame(p.f);document.getElementById("panel").innerHTML=costTable(run,p,p.chosen>=0?p.chosen:0);panel=document.getElementById("panel").textContent;expected=p.costs[p.chosen>=0?p.chosen:0][7].toFixed(4);}
const t0=performance.now();for(let k=0;k<50;k++)setFrame(Math.floor(k*maxFrame/49));const draw_ms=(performance.now()-t0)/50;
const out={errors,draw_ms,frames:maxFrame+1,run_frames:D.runs.map(r=>r.frames.length),runs:D.runs.length,plans:run.plans.length,changed:h0!==h1,stable:h1===h2,panel,expected_total:expected,panel_ok:!p||panel.indexOf(expected)>=0};
const el=document.getElementById("selftest");el.textContent=JSON.stringify(out);el.style.display="block";document.title="selftest done";}
</script></body></html>
)HTML";

}  // namespace

std::string replay_html(const sim::Scenario& sc, const std::vector<ReplayRun>& runs, const planner::CostWeights& w) {
  nlohmann::json d;
  d["scenario"] = sc.name;
  d["road"] = road(sc);
  d["weights"] = {{"target", w.target}, {"speed", w.speed}, {"jerk", w.jerk}, {"lateral_accel", w.lateral_accel},
                  {"distance_to_agents", w.distance_to_agents}, {"time_to_collision", w.time_to_collision}, {"collision", w.collision}};
  for (const ReplayRun& r : runs) d["runs"].push_back(run_json(sc, r));
  // Inside <script>: "</" would end the element.
  std::string data = d.dump();
  for (std::size_t p = data.find("</"); p != std::string::npos; p = data.find("</", p + 2)) data.replace(p, 2, "<\\/");
  std::string page = kPage;
  page.replace(page.find("@DATA@"), 6, data);
  return page;
}

void write_replay(const sim::Scenario& sc, const std::vector<ReplayRun>& runs, const planner::CostWeights& w, const std::filesystem::path& file) {
  write_file(file.string(), replay_html(sc, runs, w));
}

}  // namespace interplay::app
