<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format2.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="2">
  <name>p2os_urdf</name>
  <version>2.2.1</version>
  <description>URDF file descriptions for P2OS/ARCOS robot</description>

  <license>BSD</license>

  <url type="website">http://ros.org/wiki/p2os-purdue</url>
  <url type="bugtracker">https://github.com/allenh1/p2os/issues</url>
  <url type="repository">https://github.com/allenh1/p2os/</url>

  <maintainer email="hallen@kns.com">Hunter L. Allen</maintainer>

  <author email="hallen@kns.com">Hunter L. Allen</author>
  <author email="dfseifer@usc.edu">David Feil-Seifer</author>
  <author>Brian Gerkey</author>
  <author>Kasper Stoy</author>
  <author>Richard Vaughan</author>
  <author>Andrew Howard</author>
  <author>Tucker Hermans</author>
  <author>ActivMedia Robotics LLC</author>
  <author>MobileRobots Inc.</author>

  <buildtool_depend>catkin</buildtool_depend>

  <depend>urdf</depend>
  <depend>std_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>tf</depend>
  <depend>kdl_parser</depend>

  <exec_depend>p2os_msgs</exec_depend>
  <exec_depend>p2os_driver</exec_depend>
</package>
