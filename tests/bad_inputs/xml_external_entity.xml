<?xml version="1.0"?>
<!DOCTYPE maxpath [<!ENTITY secret SYSTEM "file://SECRET_PATH">]>
<maxpath version="1">
  <shape name="&secret;"><spline><knot point="0 0 0"/><knot point="1 0 0"/></spline></shape>
  <object name="O"><path_constraint><path shape="&secret;"/></path_constraint></object>
</maxpath>
