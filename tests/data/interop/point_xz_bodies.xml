<?xml version="1.0" encoding="utf-8"?>
<!-- Numbers from CASPR (github.com/darwinlau/CASPR), data/model_config/models/examples/Example_point_XZ -->
<bodies_system>
    <links>
      <link_rigid num="1" name="Link 1">
        <joint type="P_XZ" q_initial="1.0 1.0" q_min="0.0 -2.0" q_max="2.0 2.0"/>
        <physical>
          <mass>5</mass>
          <com_location>0.0 0.0 0.0</com_location>
          <end_location>0.0 0.0 0.0</end_location>
          <inertia ref="com">
            <Ixx>0</Ixx>
            <Iyy>0</Iyy>
            <Izz>0</Izz>
            <Ixy>0</Ixy>
            <Ixz>0</Ixz>
            <Iyz>0</Iyz>
          </inertia>
        </physical>
        <parent>
          <num>0</num>
          <location>0.0 0.0 0.0</location>
        </parent>
      </link_rigid>
    </links>
</bodies_system>
