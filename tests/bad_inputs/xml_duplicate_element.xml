<maxpath version="1">
  <time fps="30" start="0" end="10"/>
  <shape name="Line001">
    <spline closed="false">
      <knot point="0 0 0" in="0 0 0" out="10 0 0"/>
      <knot point="100 0 0" in="90 0 0" out="100 0 0"/>
    </spline>
  </shape>
  <object name="Box001">
    <path_constraint follow="true"><percent type="linear"><key time="0" value="0"/></percent><percent type="linear"><key time="0" value="5"/></percent>
      <path shape="Line001" weight="50"/>
    </path_constraint>
  </object>
</maxpath>
