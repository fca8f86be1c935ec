<maxpath version="²">
  <source application="3ds Max 2025" file="quickstart.max" exporter="maxpath_export.ms 0.1"/>
  <units meters_per_unit="0.0254"/>
  <time fps="30" start="0" end="100"/>
  <shape name="Circle001">
    <transform>1.0 0.0 0.0 0.0 1.0 0.0 0.0 0.0 1.0 0.0 0.0 20.0</transform>
    <spline closed="true">
      <knot point="100.0 0.0 0.0" in="100.0 -55.2285 0.0" out="100.0 55.2285 0.0"/>
      <knot point="0.0 100.0 0.0" in="55.2285 100.0 0.0" out="-55.2285 100.0 0.0"/>
      <knot point="-100.0 0.0 0.0" in="-100.0 55.2285 0.0" out="-100.0 -55.2285 0.0"/>
      <knot point="0.0 -100.0 0.0" in="-55.2285 -100.0 0.0" out="55.2285 -100.0 0.0"/>
    </spline>
  </shape>
  <object name="Box001">
    <path_constraint follow="true" bank="true" bank_amount="0.5" smoothness="0.5">
      <path shape="Circle001" weight="50"/>
    </path_constraint>
  </object>
</maxpath>
