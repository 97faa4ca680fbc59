<?xml version="1.0"?>
<package format="3">
  <name>big_mm_description</name>
  <version>0.1.0</version>
  <description>mobman's large example platform (meshes written by scripts/make_platforms.py)</description>
  <maintainer email="mobman@example.org">mobman</maintainer>
  <license>MIT</license>
</package>
