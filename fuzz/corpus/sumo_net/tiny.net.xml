<?xml version="1.0"?>
<net version="1.9">
  <edge id="a" from="n1" to="n2"><lane id="a_0" index="0" speed="13.89" width="3.2" shape="0,0 100,0"/></edge>
</net>
