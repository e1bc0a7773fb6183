<?xml version="1.0"?>
<!-- A stand-in URDF for the scene tests: the scene crate only checks that the file exists. -->
<robot name="stub"/>
