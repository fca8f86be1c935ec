<maxpath version="1">
  <source application="3ds Max 2025" file="aircraft_circuit.max" exported="2026-12-01T10:00:00Z" exporter="maxpath_export.ms 1.0"/>
  <units meters_per_unit="0.0254"/>
  <time fps="30" start="0" end="480"/>
  <shape name="Circuit">
    <transform>1.0 0.0 0.0 0.0 1.0 0.0 0.0 0.0 1.0 0.0 0.0 0.0</transform>
    <spline closed="true">
      <knot point="2400.0 0.0 600.0" in="2400.0 -306.4133 560.0" out="2400.0 306.4133 640.0" segment="curve" type="smooth"/>
      <knot point="1697.06 919.24 720.0" in="2097.06 702.5733 720.0" out="1297.06 1135.9067 720.0" segment="curve" type="smooth"/>
      <knot point="0.0 1300.0 600.0" in="565.6867 1300.0 640.0" out="-565.6867 1300.0 560.0" segment="curve" type="smooth"/>
      <knot point="-1697.06 919.24 480.0" in="-1297.06 1135.9067 480.0" out="-2097.06 702.5733 480.0" segment="curve" type="smooth"/>
      <knot point="-2400.0 0.0 600.0" in="-2400.0 306.4133 560.0" out="-2400.0 -306.4133 640.0" segment="curve" type="smooth"/>
      <knot point="-1697.06 -919.24 720.0" in="-2097.06 -702.5733 720.0" out="-1297.06 -1135.9067 720.0" segment="curve" type="smooth"/>
      <knot point="-0.0 -1300.0 600.0" in="-565.6867 -1300.0 640.0" out="565.6867 -1300.0 560.0" segment="curve" type="smooth"/>
      <knot point="1697.06 -919.24 480.0" in="1297.06 -1135.9067 480.0" out="2097.06 -702.5733 480.0" segment="curve" type="smooth"/>
    </spline>
  </shape>
  <object name="Cessna_172">
    <path_constraint follow="true" bank="true" bank_amount="0.8" smoothness="0.6" constant_velocity="true" loop="true" axis="y" flip="false">
      <path shape="Circuit" weight="50"/>
      <percent type="linear" ort_after="cycle">
        <key time="0" value="0"/>
        <key time="480" value="100"/>
      </percent>
    </path_constraint>
  </object>
</maxpath>
