<?xml version="1.0"?>

<robot name="pioneer3dx" xmlns:xacro="http://ros.org/wiki/xacro">
	   
  <xacro:include filename="$(find p2os_urdf)/defs/pioneer3dx_body.xacro"/>

</robot>
