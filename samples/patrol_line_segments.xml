<maxpath version="1">
  <source application="3ds Max 2025" file="patrol_line_segments.max" exported="2026-12-01T10:00:00Z" exporter="maxpath_export.ms 1.0"/>
  <units meters_per_unit="0.0254"/>
  <time fps="30" start="0" end="400"/>
  <shape name="PatrolRoute">
    <spline closed="false">
      <knot point="0.0 0.0 0.0" in="0.0 0.0 0.0" out="0.0 0.0 0.0" segment="line" type="corner"/>
      <knot point="1200.0 0.0 0.0" in="1200.0 0.0 0.0" out="1200.0 0.0 0.0" segment="line" type="corner"/>
      <knot point="1200.0 800.0 0.0" in="1200.0 800.0 0.0" out="1200.0 800.0 0.0" segment="line" type="corner"/>
      <knot point="300.0 800.0 0.0" in="300.0 800.0 0.0" out="300.0 800.0 0.0" segment="line" type="corner"/>
      <knot point="300.0 400.0 0.0" in="300.0 400.0 0.0" out="300.0 400.0 0.0" segment="line" type="corner"/>
    </spline>
  </shape>
  <object name="Guard">
    <path_constraint follow="true" constant_velocity="true" loop="false" axis="x">
      <path shape="PatrolRoute" weight="50"/>
      <percent type="linear" ort_before="constant" ort_after="ping_pong">
        <key time="0" value="0"/>
        <key time="100" value="100"/>
      </percent>
    </path_constraint>
  </object>
</maxpath>
