<?xml version="1.0"?>
<!-- LittleDog model written by the wholebody project (tools/author_models.py).
     Numbers: underactuated LittleDog.urdf (BSD-3-Clause). The source gives no
     effort or velocity limits: the 1e6 placeholders below are replaced by
     infinity when wholebody loads the model (see littledog.json).
     Capsules (lower and upper legs) are added by the loader from littledog.json. -->
<robot name="littledog">
  <link name="body">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.8"/>
      <inertia ixx="0.001625" ixy="0" ixz="0" iyy="0.009178" iyz="0" izz="0.008794"/>
    </inertial>
    <visual>
      <origin xyz="-0.0068 0 0" rpy="0 0 0"/>
      <geometry><box size="0.33 0.072 0.06"/></geometry>
    </visual>
    <collision>
      <origin xyz="-0.0068 0 0" rpy="0 0 0"/>
      <geometry><box size="0.33 0.072 0.06"/></geometry>
    </collision>
  </link>
  <link name="front_left_hip">
    <inertial>
      <origin xyz="0 0.0029 0" rpy="0 0 0"/>
      <mass value="0.0623"/>
      <inertia ixx="4e-06" ixy="0" ixz="0" iyy="1.5e-05" iyz="0" izz="1.5e-05"/>
    </inertial>
  </link>
  <link name="front_left_upper_leg">
    <inertial>
      <origin xyz="0 0 -0.0166" rpy="0 0 0"/>
      <mass value="0.1279"/>
      <inertia ixx="8.2e-05" ixy="0" ixz="0" iyy="8.9e-05" iyz="0" izz="1.5e-05"/>
    </inertial>
  </link>
  <link name="front_left_lower_leg">
    <inertial>
      <origin xyz="0 0 -0.0202" rpy="0 0 0"/>
      <mass value="0.0464"/>
      <inertia ixx="3.8e-05" ixy="0" ixz="0" iyy="3.5e-05" iyz="0" izz="4e-06"/>
    </inertial>
    <visual>
      <origin xyz="-0.0265 0 -0.0985" rpy="0 0 0"/>
      <geometry><sphere radius="0.0103"/></geometry>
    </visual>
    <collision>
      <origin xyz="-0.0265 0 -0.0985" rpy="0 0 0"/>
      <geometry><sphere radius="0.0103"/></geometry>
    </collision>
  </link>
  <link name="front_right_hip">
    <inertial>
      <origin xyz="0 -0.0029 0" rpy="0 0 0"/>
      <mass value="0.0623"/>
      <inertia ixx="4e-06" ixy="0" ixz="0" iyy="1.5e-05" iyz="0" izz="1.5e-05"/>
    </inertial>
  </link>
  <link name="front_right_upper_leg">
    <inertial>
      <origin xyz="0 0 -0.0166" rpy="0 0 0"/>
      <mass value="0.1279"/>
      <inertia ixx="8.2e-05" ixy="0" ixz="0" iyy="8.9e-05" iyz="0" izz="1.5e-05"/>
    </inertial>
  </link>
  <link name="front_right_lower_leg">
    <inertial>
      <origin xyz="0 0 -0.0202" rpy="0 0 0"/>
      <mass value="0.0464"/>
      <inertia ixx="3.8e-05" ixy="0" ixz="0" iyy="3.5e-05" iyz="0" izz="4e-06"/>
    </inertial>
    <visual>
      <origin xyz="-0.0265 0 -0.0985" rpy="0 0 0"/>
      <geometry><sphere radius="0.0103"/></geometry>
    </visual>
    <collision>
      <origin xyz="-0.0265 0 -0.0985" rpy="0 0 0"/>
      <geometry><sphere radius="0.0103"/></geometry>
    </collision>
  </link>
  <link name="back_left_hip">
    <inertial>
      <origin xyz="0 0.0029 0" rpy="0 0 0"/>
      <mass value="0.0623"/>
      <inertia ixx="4e-06" ixy="0" ixz="0" iyy="1.5e-05" iyz="0" izz="1.5e-05"/>
    </inertial>
  </link>
  <link name="back_left_upper_leg">
    <inertial>
      <origin xyz="0 0 -0.0166" rpy="0 0 0"/>
      <mass value="0.1279"/>
      <inertia ixx="8.2e-05" ixy="0" ixz="0" iyy="8.9e-05" iyz="0" izz="1.5e-05"/>
    </inertial>
  </link>
  <link name="back_left_lower_leg">
    <inertial>
      <origin xyz="0 0 -0.0202" rpy="0 0 0"/>
      <mass value="0.0464"/>
      <inertia ixx="3.8e-05" ixy="0" ixz="0" iyy="3.5e-05" iyz="0" izz="4e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0265 0 -0.0985" rpy="0 0 0"/>
      <geometry><sphere radius="0.0103"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0265 0 -0.0985" rpy="0 0 0"/>
      <geometry><sphere radius="0.0103"/></geometry>
    </collision>
  </link>
  <link name="back_right_hip">
    <inertial>
      <origin xyz="0 -0.0029 0" rpy="0 0 0"/>
      <mass value="0.0623"/>
      <inertia ixx="4e-06" ixy="0" ixz="0" iyy="1.5e-05" iyz="0" izz="1.5e-05"/>
    </inertial>
  </link>
  <link name="back_right_upper_leg">
    <inertial>
      <origin xyz="0 0 -0.0166" rpy="0 0 0"/>
      <mass value="0.1279"/>
      <inertia ixx="8.2e-05" ixy="0" ixz="0" iyy="8.9e-05" iyz="0" izz="1.5e-05"/>
    </inertial>
  </link>
  <link name="back_right_lower_leg">
    <inertial>
      <origin xyz="0 0 -0.0202" rpy="0 0 0"/>
      <mass value="0.0464"/>
      <inertia ixx="3.8e-05" ixy="0" ixz="0" iyy="3.5e-05" iyz="0" izz="4e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0265 0 -0.0985" rpy="0 0 0"/>
      <geometry><sphere radius="0.0103"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0265 0 -0.0985" rpy="0 0 0"/>
      <geometry><sphere radius="0.0103"/></geometry>
    </collision>
  </link>
  <joint name="front_left_hip_roll" type="revolute">
    <parent link="body"/>
    <child link="front_left_hip"/>
    <origin xyz="0.101 0.03625 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="1e6" velocity="1e6"/>
  </joint>
  <joint name="front_left_hip_pitch" type="revolute">
    <parent link="front_left_hip"/>
    <child link="front_left_upper_leg"/>
    <origin xyz="0 0.0236 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.5" upper="2.4" effort="1e6" velocity="1e6"/>
  </joint>
  <joint name="front_left_knee" type="revolute">
    <parent link="front_left_upper_leg"/>
    <child link="front_left_lower_leg"/>
    <origin xyz="0 0 -0.0751" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1" upper="1" effort="1e6" velocity="1e6"/>
  </joint>
  <joint name="front_right_hip_roll" type="revolute">
    <parent link="body"/>
    <child link="front_right_hip"/>
    <origin xyz="0.101 -0.03625 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="1e6" velocity="1e6"/>
  </joint>
  <joint name="front_right_hip_pitch" type="revolute">
    <parent link="front_right_hip"/>
    <child link="front_right_upper_leg"/>
    <origin xyz="0 -0.0236 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.5" upper="2.4" effort="1e6" velocity="1e6"/>
  </joint>
  <joint name="front_right_knee" type="revolute">
    <parent link="front_right_upper_leg"/>
    <child link="front_right_lower_leg"/>
    <origin xyz="0 0 -0.0751" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1" upper="1" effort="1e6" velocity="1e6"/>
  </joint>
  <joint name="back_left_hip_roll" type="revolute">
    <parent link="body"/>
    <child link="back_left_hip"/>
    <origin xyz="-0.101 0.03625 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="1e6" velocity="1e6"/>
  </joint>
  <joint name="back_left_hip_pitch" type="revolute">
    <parent link="back_left_hip"/>
    <child link="back_left_upper_leg"/>
    <origin xyz="0 0.0236 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.4" upper="3.5" effort="1e6" velocity="1e6"/>
  </joint>
  <joint name="back_left_knee" type="revolute">
    <parent link="back_left_upper_leg"/>
    <child link="back_left_lower_leg"/>
    <origin xyz="0 0 -0.0751" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="3.1" effort="1e6" velocity="1e6"/>
  </joint>
  <joint name="back_right_hip_roll" type="revolute">
    <parent link="body"/>
    <child link="back_right_hip"/>
    <origin xyz="-0.101 -0.03625 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="1e6" velocity="1e6"/>
  </joint>
  <joint name="back_right_hip_pitch" type="revolute">
    <parent link="back_right_hip"/>
    <child link="back_right_upper_leg"/>
    <origin xyz="0 -0.0207 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.4" upper="3.5" effort="1e6" velocity="1e6"/>
  </joint>
  <joint name="back_right_knee" type="revolute">
    <parent link="back_right_upper_leg"/>
    <child link="back_right_lower_leg"/>
    <origin xyz="0 0 -0.0751" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="3.1" effort="1e6" velocity="1e6"/>
  </joint>
</robot>
