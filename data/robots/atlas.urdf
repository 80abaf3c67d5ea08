<?xml version="1.0"?>
<!-- Atlas v5 model written by the wholebody project (tools/author_models.py).
     Numbers: RobotLocomotion/models atlas_convex_hull.urdf (BSD-3-Clause);
     primitive shapes: osrf/drcsim atlas_v5_simple_shapes.urdf (Apache-2.0); its cylinders
     are capsules in atlas.json or boxes here (flat ones).
     Sensor placeholder links are lumped into their parent links. -->
<robot name="atlas">
  <link name="pelvis">
    <inertial>
      <origin xyz="0.0111 0 0.0271" rpy="0 0 0"/>
      <mass value="9.509"/>
      <inertia ixx="0.1244" ixy="0.0008" ixz="-0.0007" iyy="0.0958" iyz="-0.0005" izz="0.1167"/>
    </inertial>
    <visual>
      <origin xyz="0.046 0 0.01" rpy="1.5708 0 0"/>
      <geometry><box size="0.1949699236 0.1949699236 0.06"/></geometry>
    </visual>
    <visual>
      <origin xyz="-0.03 0 0.01" rpy="1.5708 0 0"/>
      <geometry><box size="0.1949699236 0.1949699236 0.06"/></geometry>
    </visual>
    <visual>
      <origin xyz="0.01 0.042 0.09" rpy="0 0 0"/>
      <geometry><box size="0.2835926161 0.2835926161 0.05"/></geometry>
    </visual>
    <visual>
      <origin xyz="0.01 -0.042 0.09" rpy="0 0 0"/>
      <geometry><box size="0.2835926161 0.2835926161 0.05"/></geometry>
    </visual>
    <visual>
      <origin xyz="-0.1 0 -0.02" rpy="0 0 0"/>
      <geometry><box size="0.1 0.15 0.2"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.046 0 0.01" rpy="1.5708 0 0"/>
      <geometry><box size="0.1949699236 0.1949699236 0.06"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.03 0 0.01" rpy="1.5708 0 0"/>
      <geometry><box size="0.1949699236 0.1949699236 0.06"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.01 0.042 0.09" rpy="0 0 0"/>
      <geometry><box size="0.2835926161 0.2835926161 0.05"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.01 -0.042 0.09" rpy="0 0 0"/>
      <geometry><box size="0.2835926161 0.2835926161 0.05"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.1 0 -0.02" rpy="0 0 0"/>
      <geometry><box size="0.1 0.15 0.2"/></geometry>
    </collision>
  </link>
  <link name="ltorso">
    <inertial>
      <origin xyz="-0.0112984 -3.15366e-06 0.0746835" rpy="0 0 0"/>
      <mass value="2.27"/>
      <inertia ixx="0.0039092" ixy="-5.04491e-08" ixz="-0.000342157" iyy="0.00341694" iyz="4.87119e-07" izz="0.00174492"/>
    </inertial>
  </link>
  <link name="mtorso">
    <inertial>
      <origin xyz="-0.00816266 -0.0131245 0.0305974" rpy="0 0 0"/>
      <mass value="0.799"/>
      <inertia ixx="0.000454181" ixy="-6.10764e-05" ixz="3.94009e-05" iyy="0.000483282" iyz="5.27463e-05" izz="0.000444215"/>
    </inertial>
  </link>
  <link name="utorso">
    <inertial>
      <origin xyz="-0.06168657944 0.002294563226 0.3168093383" rpy="0 0 0"/>
      <mass value="84.609"/>
      <inertia ixx="1.623893631" ixy="-0.03190032417" ixz="0.08166179765" iyy="1.655377241" iyz="0.0472153677" izz="0.5773621205"/>
    </inertial>
    <visual>
      <origin xyz="-0.102 0 0.28325" rpy="0 0 0"/>
      <geometry><box size="0.4 0.35 0.5665"/></geometry>
    </visual>
    <visual>
      <origin xyz="0.2 0 0.46" rpy="0 1.5707 0"/>
      <geometry><box size="0.13 0.5 0.1"/></geometry>
    </visual>
    <visual>
      <origin xyz="0.2 0 0.285" rpy="0 1.7 0"/>
      <geometry><box size="0.2 0.23 0.1"/></geometry>
    </visual>
    <visual>
      <origin xyz="0.15 0 0.1" rpy="0 2 0"/>
      <geometry><box size="0.2 0.18 0.1"/></geometry>
    </visual>
    <visual>
      <origin xyz="-0.035 0 0.6265" rpy="0 0 0"/>
      <geometry><box size="0.506306 0.341719 0.12"/></geometry>
    </visual>
    <visual>
      <origin xyz="-0.029 0 0.731" rpy="0 -0.65 0"/>
      <geometry><box size="0.2 0.25 0.01"/></geometry>
    </visual>
    <visual>
      <origin xyz="0.261 0.156 0.6215" rpy="1.5707 0 0"/>
      <geometry><box size="0.0974849618 0.0974849618 0.016"/></geometry>
    </visual>
    <visual>
      <origin xyz="0.261 -0.156 0.6215" rpy="1.5707 0 0"/>
      <geometry><box size="0.0974849618 0.0974849618 0.016"/></geometry>
    </visual>
    <collision>
      <origin xyz="-0.102 0 0.25" rpy="0 0 0"/>
      <geometry><box size="0.4 0.35 0.5"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.2 0 0.46" rpy="0 1.5707 0"/>
      <geometry><box size="0.13 0.5 0.1"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.2 0 0.285" rpy="0 1.7 0"/>
      <geometry><box size="0.2 0.23 0.1"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.15 0 0.1" rpy="0 2 0"/>
      <geometry><box size="0.2 0.18 0.1"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.035 0 0.6265" rpy="0 0 0"/>
      <geometry><box size="0.506306 0.341719 0.12"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.029 0 0.731" rpy="0 -0.65 0"/>
      <geometry><box size="0.2 0.25 0.01"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.261 0.156 0.6215" rpy="1.5707 0 0"/>
      <geometry><box size="0.0974849618 0.0974849618 0.016"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.261 -0.156 0.6215" rpy="1.5707 0 0"/>
      <geometry><box size="0.0974849618 0.0974849618 0.016"/></geometry>
    </collision>
  </link>
  <link name="l_clav">
    <inertial>
      <origin xyz="0 0 -0.084" rpy="0 0 0"/>
      <mass value="4.466"/>
      <inertia ixx="0.011" ixy="0" ixz="0" iyy="0.009" iyz="0.004" izz="0.004"/>
    </inertial>
    <visual>
      <origin xyz="0.004 -0.064 -0.247" rpy="1.05 0 0"/>
      <geometry><box size="0.1 0.07 0.072"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.004 -0.064 -0.247" rpy="1.05 0 0"/>
      <geometry><box size="0.1 0.07 0.072"/></geometry>
    </collision>
  </link>
  <link name="l_scap">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="3.899"/>
      <inertia ixx="0.00319" ixy="0" ixz="0" iyy="0.00583" iyz="0" izz="0.00583"/>
    </inertial>
    <visual>
      <origin xyz="-0.005 -0.115 -0.014" rpy="1.5708 0 0"/>
      <geometry><box size="0.1010298695 0.1010298695 0.105"/></geometry>
    </visual>
    <visual>
      <origin xyz="-0.005 -0.075 -0.015" rpy="0 0 0"/>
      <geometry><box size="0.16 0.17 0.08"/></geometry>
    </visual>
    <visual>
      <origin xyz="0.076 -0.0615 0.0128" rpy="2.25 0 0"/>
      <geometry><box size="0.02 0.029 0.018"/></geometry>
    </visual>
    <visual>
      <origin xyz="-0.075 0.015 0.019" rpy="1 0 0"/>
      <geometry><box size="0.028 0.09 0.05"/></geometry>
    </visual>
    <collision>
      <origin xyz="-0.005 -0.115 -0.014" rpy="1.5708 0 0"/>
      <geometry><box size="0.1010298695 0.1010298695 0.105"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.005 -0.075 -0.015" rpy="0 0 0"/>
      <geometry><box size="0.16 0.17 0.08"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.076 -0.0615 0.0128" rpy="2.25 0 0"/>
      <geometry><box size="0.02 0.029 0.018"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.075 0.015 0.019" rpy="1 0 0"/>
      <geometry><box size="0.028 0.09 0.05"/></geometry>
    </collision>
  </link>
  <link name="l_uarm">
    <inertial>
      <origin xyz="0 0.065 0" rpy="0 0 0"/>
      <mass value="4.386"/>
      <inertia ixx="0.00656" ixy="0" ixz="0" iyy="0.00358" iyz="0" izz="0.00656"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.035 -0.005" rpy="1.5708 0 0"/>
      <geometry><box size="0.1152095003 0.1152095003 0.11"/></geometry>
    </visual>
    <visual>
      <origin xyz="-0.01 -0.043 0.002" rpy="0 1.5708 0"/>
      <geometry><box size="0.05 0.07 0.15"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 -0.035 -0.005" rpy="1.5708 0 0"/>
      <geometry><box size="0.1152095003 0.1152095003 0.11"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.01 -0.043 0.002" rpy="0 1.5708 0"/>
      <geometry><box size="0.05 0.07 0.15"/></geometry>
    </collision>
  </link>
  <link name="l_larm">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="3.248"/>
      <inertia ixx="0.00265" ixy="0" ixz="0" iyy="0.00446" iyz="0" izz="0.00446"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.075 -0.01" rpy="-1.5708 0 0"/>
      <geometry><box size="0.0903951464 0.0903951464 0.04"/></geometry>
    </visual>
    <visual>
      <origin xyz="-0.07 -0.077 -0.015" rpy="0 0 0"/>
      <geometry><box size="0.025 0.155 0.07"/></geometry>
    </visual>
    <visual>
      <origin xyz="0.05 -0.067 -0.009" rpy="0 0 0"/>
      <geometry><box size="0.025 0.06 0.06"/></geometry>
    </visual>
    <visual>
      <origin xyz="-0.032 -0.071 -0.06" rpy="0 0 0"/>
      <geometry><box size="0.04 0.115 0.05"/></geometry>
    </visual>
    <visual>
      <origin xyz="0.03 0.01 -0.05" rpy="0 0 0"/>
      <geometry><box size="0.045 0.055 0.023"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 -0.075 -0.01" rpy="-1.5708 0 0"/>
      <geometry><box size="0.0903951464 0.0903951464 0.04"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.07 -0.077 -0.015" rpy="0 0 0"/>
      <geometry><box size="0.025 0.155 0.07"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.05 -0.067 -0.009" rpy="0 0 0"/>
      <geometry><box size="0.025 0.06 0.06"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.032 -0.071 -0.06" rpy="0 0 0"/>
      <geometry><box size="0.04 0.115 0.05"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.03 0.01 -0.05" rpy="0 0 0"/>
      <geometry><box size="0.045 0.055 0.023"/></geometry>
    </collision>
  </link>
  <link name="l_ufarm">
    <inertial>
      <origin xyz="0.00015 0.08296 0.00037" rpy="0 0 0"/>
      <mass value="2.4798"/>
      <inertia ixx="0.012731" ixy="0" ixz="0" iyy="0.002857" iyz="0" izz="0.011948"/>
    </inertial>
    <visual>
      <origin xyz="0 0.15 0" rpy="1.57 0 0"/>
      <geometry><box size="0.0939400541 0.0939400541 0.1"/></geometry>
    </visual>
    <visual>
      <origin xyz="-0.001 0.07 0" rpy="0 1.5708 0"/>
      <geometry><box size="0.08 0.09 0.11"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0.15 0" rpy="1.57 0 0"/>
      <geometry><box size="0.0939400541 0.0939400541 0.1"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.001 0.07 0" rpy="0 1.5708 0"/>
      <geometry><box size="0.08 0.09 0.11"/></geometry>
    </collision>
  </link>
  <link name="l_lfarm">
    <inertial>
      <origin xyz="0.00017 -0.02515 0.00163" rpy="0 0 0"/>
      <mass value="0.648"/>
      <inertia ixx="0.000764" ixy="0" ixz="0" iyy="0.000429" iyz="0" izz="0.000825"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.104 0" rpy="1.5708 0 0"/>
      <geometry><box size="0.05494606938 0.05494606938 0.02"/></geometry>
    </visual>
    <visual>
      <origin xyz="0 -0.087 0" rpy="1.5708 0 0"/>
      <geometry><box size="0.07976042329 0.07976042329 0.015"/></geometry>
    </visual>
    <visual>
      <origin xyz="0 -0.075 0" rpy="1.5708 0 0"/>
      <geometry><box size="0.09216760025 0.09216760025 0.015"/></geometry>
    </visual>
    <visual>
      <origin xyz="0 -0.052 0" rpy="1.5708 0 0"/>
      <geometry><box size="0.07621551559 0.07621551559 0.027"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 -0.104 0" rpy="1.5708 0 0"/>
      <geometry><box size="0.05494606938 0.05494606938 0.02"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 -0.087 0" rpy="1.5708 0 0"/>
      <geometry><box size="0.07976042329 0.07976042329 0.015"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 -0.075 0" rpy="1.5708 0 0"/>
      <geometry><box size="0.09216760025 0.09216760025 0.015"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 -0.052 0" rpy="1.5708 0 0"/>
      <geometry><box size="0.07621551559 0.07621551559 0.027"/></geometry>
    </collision>
  </link>
  <link name="l_hand">
    <inertial>
      <origin xyz="0.0001366047668 -0.08786430911 1.707559585e-05" rpy="0 0 0"/>
      <mass value="0.6839"/>
      <inertia ixx="0.0005552037838" ixy="-5.861710542e-07" ixz="-2.732095336e-10" iyy="0.0004870022198" iyz="-7.327138178e-08" izz="0.0005462059353"/>
    </inertial>
    <visual>
      <origin xyz="-0.00026 -0.236 0.0025" rpy="0 0 0"/>
      <geometry><box size="0.12791 0.242 0.2384"/></geometry>
    </visual>
    <collision>
      <origin xyz="-0.00026 -0.236 0.0025" rpy="0 0 0"/>
      <geometry><box size="0.12791 0.242 0.2384"/></geometry>
    </collision>
  </link>
  <link name="head">
    <inertial>
      <origin xyz="-0.05261140588 3.398722113e-05 0.02606886335" rpy="0 0 0"/>
      <mass value="2.087564"/>
      <inertia ixx="0.0120995596" ixy="-9.265210521e-07" ixz="-0.0004500744981" iyy="0.01334090672" iyz="-2.133134798e-06" izz="0.01337438886"/>
    </inertial>
    <visual>
      <origin xyz="-0.06589 -0.0004 0.05443" rpy="0 0 0"/>
      <geometry><box size="0.17382 0.271 0.17274"/></geometry>
    </visual>
    <collision>
      <origin xyz="-0.06589 -0.0004 0.05443" rpy="0 0 0"/>
      <geometry><box size="0.17382 0.271 0.17274"/></geometry>
    </collision>
  </link>
  <link name="r_clav">
    <inertial>
      <origin xyz="0 0 -0.084" rpy="0 0 0"/>
      <mass value="4.466"/>
      <inertia ixx="0.011" ixy="0" ixz="0" iyy="0.009" iyz="0.004" izz="0.004"/>
    </inertial>
    <visual>
      <origin xyz="0.004 -0.064 -0.247" rpy="1.05 0 0"/>
      <geometry><box size="0.1 0.07 0.072"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.004 -0.064 -0.247" rpy="1.05 0 0"/>
      <geometry><box size="0.1 0.07 0.072"/></geometry>
    </collision>
  </link>
  <link name="r_scap">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="3.899"/>
      <inertia ixx="0.00319" ixy="0" ixz="0" iyy="0.00583" iyz="0" izz="0.00583"/>
    </inertial>
    <visual>
      <origin xyz="-0.005 -0.115 -0.014" rpy="1.5708 0 0"/>
      <geometry><box size="0.1010298695 0.1010298695 0.105"/></geometry>
    </visual>
    <visual>
      <origin xyz="-0.005 -0.075 -0.015" rpy="0 0 0"/>
      <geometry><box size="0.16 0.17 0.08"/></geometry>
    </visual>
    <visual>
      <origin xyz="0.076 -0.0615 0.0128" rpy="2.25 0 0"/>
      <geometry><box size="0.02 0.029 0.018"/></geometry>
    </visual>
    <visual>
      <origin xyz="-0.075 0.015 0.019" rpy="1 0 0"/>
      <geometry><box size="0.028 0.09 0.05"/></geometry>
    </visual>
    <collision>
      <origin xyz="-0.005 -0.115 -0.014" rpy="1.5708 0 0"/>
      <geometry><box size="0.1010298695 0.1010298695 0.105"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.005 -0.075 -0.015" rpy="0 0 0"/>
      <geometry><box size="0.16 0.17 0.08"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.076 -0.0615 0.0128" rpy="2.25 0 0"/>
      <geometry><box size="0.02 0.029 0.018"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.075 0.015 0.019" rpy="1 0 0"/>
      <geometry><box size="0.028 0.09 0.05"/></geometry>
    </collision>
  </link>
  <link name="r_uarm">
    <inertial>
      <origin xyz="0 0.065 0" rpy="0 0 0"/>
      <mass value="4.386"/>
      <inertia ixx="0.00656" ixy="0" ixz="0" iyy="0.00358" iyz="0" izz="0.00656"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.035 -0.005" rpy="1.5708 0 0"/>
      <geometry><box size="0.1152095003 0.1152095003 0.11"/></geometry>
    </visual>
    <visual>
      <origin xyz="-0.01 -0.043 0.002" rpy="0 1.5708 0"/>
      <geometry><box size="0.05 0.07 0.15"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 -0.035 -0.005" rpy="1.5708 0 0"/>
      <geometry><box size="0.1152095003 0.1152095003 0.11"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.01 -0.043 0.002" rpy="0 1.5708 0"/>
      <geometry><box size="0.05 0.07 0.15"/></geometry>
    </collision>
  </link>
  <link name="r_larm">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="3.248"/>
      <inertia ixx="0.00265" ixy="0" ixz="0" iyy="0.00446" iyz="0" izz="0.00446"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.075 -0.01" rpy="-1.5708 0 0"/>
      <geometry><box size="0.0903951464 0.0903951464 0.04"/></geometry>
    </visual>
    <visual>
      <origin xyz="-0.07 -0.077 -0.015" rpy="0 0 0"/>
      <geometry><box size="0.025 0.155 0.07"/></geometry>
    </visual>
    <visual>
      <origin xyz="0.05 -0.067 -0.009" rpy="0 0 0"/>
      <geometry><box size="0.025 0.06 0.06"/></geometry>
    </visual>
    <visual>
      <origin xyz="-0.032 -0.071 -0.06" rpy="0 0 0"/>
      <geometry><box size="0.04 0.115 0.05"/></geometry>
    </visual>
    <visual>
      <origin xyz="0.03 0.01 -0.05" rpy="0 0 0"/>
      <geometry><box size="0.045 0.055 0.023"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 -0.075 -0.01" rpy="-1.5708 0 0"/>
      <geometry><box size="0.0903951464 0.0903951464 0.04"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.07 -0.077 -0.015" rpy="0 0 0"/>
      <geometry><box size="0.025 0.155 0.07"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.05 -0.067 -0.009" rpy="0 0 0"/>
      <geometry><box size="0.025 0.06 0.06"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.032 -0.071 -0.06" rpy="0 0 0"/>
      <geometry><box size="0.04 0.115 0.05"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.03 0.01 -0.05" rpy="0 0 0"/>
      <geometry><box size="0.045 0.055 0.023"/></geometry>
    </collision>
  </link>
  <link name="r_ufarm">
    <inertial>
      <origin xyz="0.00015 0.08296 0.00037" rpy="0 0 0"/>
      <mass value="2.4798"/>
      <inertia ixx="0.012731" ixy="0" ixz="0" iyy="0.002857" iyz="0" izz="0.011948"/>
    </inertial>
    <visual>
      <origin xyz="0 0.15 0" rpy="1.57 0 0"/>
      <geometry><box size="0.0939400541 0.0939400541 0.1"/></geometry>
    </visual>
    <visual>
      <origin xyz="-0.001 0.07 0" rpy="0 1.5708 0"/>
      <geometry><box size="0.08 0.09 0.11"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0.15 0" rpy="1.57 0 0"/>
      <geometry><box size="0.0939400541 0.0939400541 0.1"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.001 0.07 0" rpy="0 1.5708 0"/>
      <geometry><box size="0.08 0.09 0.11"/></geometry>
    </collision>
  </link>
  <link name="r_lfarm">
    <inertial>
      <origin xyz="0.00017 -0.02515 0.00163" rpy="0 0 0"/>
      <mass value="0.648"/>
      <inertia ixx="0.000764" ixy="0" ixz="0" iyy="0.000429" iyz="0" izz="0.000825"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.104 0" rpy="1.5708 0 0"/>
      <geometry><box size="0.05494606938 0.05494606938 0.02"/></geometry>
    </visual>
    <visual>
      <origin xyz="0 -0.087 0" rpy="1.5708 0 0"/>
      <geometry><box size="0.07976042329 0.07976042329 0.015"/></geometry>
    </visual>
    <visual>
      <origin xyz="0 -0.075 0" rpy="1.5708 0 0"/>
      <geometry><box size="0.09216760025 0.09216760025 0.015"/></geometry>
    </visual>
    <visual>
      <origin xyz="0 -0.052 0" rpy="1.5708 0 0"/>
      <geometry><box size="0.07621551559 0.07621551559 0.027"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 -0.104 0" rpy="1.5708 0 0"/>
      <geometry><box size="0.05494606938 0.05494606938 0.02"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 -0.087 0" rpy="1.5708 0 0"/>
      <geometry><box size="0.07976042329 0.07976042329 0.015"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 -0.075 0" rpy="1.5708 0 0"/>
      <geometry><box size="0.09216760025 0.09216760025 0.015"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 -0.052 0" rpy="1.5708 0 0"/>
      <geometry><box size="0.07621551559 0.07621551559 0.027"/></geometry>
    </collision>
  </link>
  <link name="r_hand">
    <inertial>
      <origin xyz="0.0001366047668 -0.08786430911 1.707559585e-05" rpy="0 0 0"/>
      <mass value="0.6839"/>
      <inertia ixx="0.0005552037838" ixy="-5.861710542e-07" ixz="-2.732095336e-10" iyy="0.0004870022198" iyz="-7.327138178e-08" izz="0.0005462059353"/>
    </inertial>
    <visual>
      <origin xyz="-0.00026 -0.236 0.0025" rpy="0 0 0"/>
      <geometry><box size="0.12791 0.242 0.2384"/></geometry>
    </visual>
    <collision>
      <origin xyz="-0.00026 -0.236 0.0025" rpy="0 0 0"/>
      <geometry><box size="0.12791 0.242 0.2384"/></geometry>
    </collision>
  </link>
  <link name="l_uglut">
    <inertial>
      <origin xyz="0.00529262 -0.00344732 0.00313046" rpy="0 0 0"/>
      <mass value="1.959"/>
      <inertia ixx="0.00074276" ixy="-3.79607e-08" ixz="-2.79549e-05" iyy="0.000688179" iyz="-3.2735e-08" izz="0.00041242"/>
    </inertial>
    <visual>
      <origin xyz="0.01 0.005 0" rpy="0.52539 0 0"/>
      <geometry><box size="0.05 0.1 0.1"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.01 0.005 0" rpy="0.52539 0 0"/>
      <geometry><box size="0.05 0.1 0.1"/></geometry>
    </collision>
  </link>
  <link name="l_lglut">
    <inertial>
      <origin xyz="0.0133341 0.0170484 -0.0312052" rpy="0 0 0"/>
      <mass value="0.898"/>
      <inertia ixx="0.000691326" ixy="-2.24344e-05" ixz="2.50508e-06" iyy="0.00126856" iyz="0.000137862" izz="0.00106487"/>
    </inertial>
    <visual>
      <origin xyz="0.015 0.026 -0.028" rpy="0 0 0"/>
      <geometry><box size="0.125 0.05 0.08"/></geometry>
    </visual>
    <visual>
      <origin xyz="0.01 0.02 0.01" rpy="0 0 0"/>
      <geometry><box size="0.0975 0.069 0.103"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.015 0.026 -0.028" rpy="0 0 0"/>
      <geometry><box size="0.125 0.05 0.08"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.01 0.02 0.01" rpy="0 0 0"/>
      <geometry><box size="0.0975 0.069 0.103"/></geometry>
    </collision>
  </link>
  <link name="l_uleg">
    <inertial>
      <origin xyz="0 0 -0.21" rpy="0 0 0"/>
      <mass value="8.204"/>
      <inertia ixx="0.09" ixy="0" ixz="0" iyy="0.09" iyz="0" izz="0.02"/>
    </inertial>
    <visual>
      <origin xyz="-0.0199 0.00585 -0.122" rpy="0 0 0"/>
      <geometry><box size="0.1595208466 0.1595208466 0.15"/></geometry>
    </visual>
    <visual>
      <origin xyz="-0.007 -0.053 -0.052" rpy="0 0 0"/>
      <geometry><box size="0.07 0.038 0.15"/></geometry>
    </visual>
    <visual>
      <origin xyz="-0.017 0.0595 -0.049" rpy="0 0 0"/>
      <geometry><box size="0.07 0.038 0.14"/></geometry>
    </visual>
    <collision>
      <origin xyz="-0.0199 0.00585 -0.122" rpy="0 0 0"/>
      <geometry><box size="0.1595208466 0.1595208466 0.15"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.007 -0.053 -0.052" rpy="0 0 0"/>
      <geometry><box size="0.07 0.038 0.15"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.017 0.0595 -0.049" rpy="0 0 0"/>
      <geometry><box size="0.07 0.038 0.14"/></geometry>
    </collision>
  </link>
  <link name="l_lleg">
    <inertial>
      <origin xyz="0.001 0 -0.187" rpy="0 0 0"/>
      <mass value="4.515"/>
      <inertia ixx="0.077" ixy="0" ixz="-0.003" iyy="0.076" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="l_talus">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.125"/>
      <inertia ixx="1.01674e-05" ixy="0" ixz="0" iyy="8.42775e-06" iyz="0" izz="1.30101e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <geometry><box size="0.01834135245 0.01834135245 0.010059"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <geometry><box size="0.01834135245 0.01834135245 0.010059"/></geometry>
    </collision>
  </link>
  <link name="l_foot">
    <inertial>
      <origin xyz="0.027 0 -0.067" rpy="0 0 0"/>
      <mass value="2.41"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.007" iyz="0" izz="0.008"/>
    </inertial>
    <visual>
      <origin xyz="0.023 0 -0.049119" rpy="0 0 0"/>
      <geometry><box size="0.227 0.133887 0.05"/></geometry>
    </visual>
    <visual>
      <origin xyz="0.1225 0 -0.0641" rpy="0 0 0"/>
      <geometry><box size="0.1 0.08 0.02"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.023 0 -0.049119" rpy="0 0 0"/>
      <geometry><box size="0.227 0.133887 0.05"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.1225 0 -0.0641" rpy="0 0 0"/>
      <geometry><box size="0.1 0.08 0.02"/></geometry>
    </collision>
  </link>
  <link name="r_uglut">
    <inertial>
      <origin xyz="0.00529262 0.00344732 0.00313046" rpy="0 0 0"/>
      <mass value="1.959"/>
      <inertia ixx="0.00074276" ixy="3.79607e-08" ixz="-2.79549e-05" iyy="0.000688179" iyz="3.2735e-08" izz="0.00041242"/>
    </inertial>
    <visual>
      <origin xyz="0.01 -0.005 0" rpy="-0.52539 0 0"/>
      <geometry><box size="0.05 0.1 0.1"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.01 -0.005 0" rpy="-0.52539 0 0"/>
      <geometry><box size="0.05 0.1 0.1"/></geometry>
    </collision>
  </link>
  <link name="r_lglut">
    <inertial>
      <origin xyz="0.0133341 -0.0170484 -0.0312052" rpy="0 0 0"/>
      <mass value="0.898"/>
      <inertia ixx="0.000691326" ixy="2.24344e-05" ixz="2.50508e-06" iyy="0.00126856" iyz="-0.000137862" izz="0.00106487"/>
    </inertial>
    <visual>
      <origin xyz="0.015 -0.026 -0.028" rpy="0 0 0"/>
      <geometry><box size="0.125 0.05 0.08"/></geometry>
    </visual>
    <visual>
      <origin xyz="0.01 -0.02 0.01" rpy="0 0 0"/>
      <geometry><box size="0.0975 0.069 0.103"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.015 -0.026 -0.028" rpy="0 0 0"/>
      <geometry><box size="0.125 0.05 0.08"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.01 -0.02 0.01" rpy="0 0 0"/>
      <geometry><box size="0.0975 0.069 0.103"/></geometry>
    </collision>
  </link>
  <link name="r_uleg">
    <inertial>
      <origin xyz="0 0 -0.21" rpy="0 0 0"/>
      <mass value="8.204"/>
      <inertia ixx="0.09" ixy="0" ixz="0" iyy="0.09" iyz="0" izz="0.02"/>
    </inertial>
    <visual>
      <origin xyz="-0.0199 -0.00585 -0.122" rpy="0 0 0"/>
      <geometry><box size="0.1595208466 0.1595208466 0.15"/></geometry>
    </visual>
    <visual>
      <origin xyz="-0.007 0.053 -0.052" rpy="0 0 0"/>
      <geometry><box size="0.07 0.038 0.15"/></geometry>
    </visual>
    <visual>
      <origin xyz="-0.017 -0.0595 -0.049" rpy="0 0 0"/>
      <geometry><box size="0.07 0.038 0.14"/></geometry>
    </visual>
    <collision>
      <origin xyz="-0.0199 -0.00585 -0.122" rpy="0 0 0"/>
      <geometry><box size="0.1595208466 0.1595208466 0.15"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.007 0.053 -0.052" rpy="0 0 0"/>
      <geometry><box size="0.07 0.038 0.15"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.017 -0.0595 -0.049" rpy="0 0 0"/>
      <geometry><box size="0.07 0.038 0.14"/></geometry>
    </collision>
  </link>
  <link name="r_lleg">
    <inertial>
      <origin xyz="0.001 0 -0.187" rpy="0 0 0"/>
      <mass value="4.515"/>
      <inertia ixx="0.077" ixy="0" ixz="-0.003" iyy="0.076" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="r_talus">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.125"/>
      <inertia ixx="1.01674e-05" ixy="0" ixz="0" iyy="8.42775e-06" iyz="0" izz="1.30101e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <geometry><box size="0.01834135245 0.01834135245 0.010059"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <geometry><box size="0.01834135245 0.01834135245 0.010059"/></geometry>
    </collision>
  </link>
  <link name="r_foot">
    <inertial>
      <origin xyz="0.027 0 -0.067" rpy="0 0 0"/>
      <mass value="2.41"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.007" iyz="0" izz="0.008"/>
    </inertial>
    <visual>
      <origin xyz="0.023 0 -0.049119" rpy="0 0 0"/>
      <geometry><box size="0.227 0.133887 0.05"/></geometry>
    </visual>
    <visual>
      <origin xyz="0.1225 0 -0.0641" rpy="0 0 0"/>
      <geometry><box size="0.1 0.08 0.02"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.023 0 -0.049119" rpy="0 0 0"/>
      <geometry><box size="0.227 0.133887 0.05"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.1225 0 -0.0641" rpy="0 0 0"/>
      <geometry><box size="0.1 0.08 0.02"/></geometry>
    </collision>
  </link>
  <joint name="back_bkz" type="revolute">
    <parent link="pelvis"/>
    <child link="ltorso"/>
    <origin xyz="-0.0125 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.663225" upper="0.663225" effort="106" velocity="12"/>
  </joint>
  <joint name="back_bky" type="revolute">
    <parent link="ltorso"/>
    <child link="mtorso"/>
    <origin xyz="0 0 0.162" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.219388" upper="0.538783" effort="445" velocity="9"/>
  </joint>
  <joint name="back_bkx" type="revolute">
    <parent link="mtorso"/>
    <child link="utorso"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.523599" upper="0.523599" effort="300" velocity="12"/>
  </joint>
  <joint name="l_arm_shz" type="revolute">
    <parent link="utorso"/>
    <child link="l_clav"/>
    <origin xyz="0.1406 0.2256 0.4776" rpy="0 0 3.14159"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5708" upper="0.785398" effort="87" velocity="12"/>
  </joint>
  <joint name="l_arm_shx" type="revolute">
    <parent link="l_clav"/>
    <child link="l_scap"/>
    <origin xyz="0 -0.11 -0.245" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-1.5708" upper="1.5708" effort="99" velocity="12"/>
  </joint>
  <joint name="l_arm_ely" type="revolute">
    <parent link="l_scap"/>
    <child link="l_uarm"/>
    <origin xyz="0 -0.187 -0.016" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="3.14159" effort="63" velocity="12"/>
  </joint>
  <joint name="l_arm_elx" type="revolute">
    <parent link="l_uarm"/>
    <child link="l_larm"/>
    <origin xyz="0 -0.119 0.0092" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="0" upper="2.35619" effort="112" velocity="12"/>
  </joint>
  <joint name="l_arm_uwy" type="revolute">
    <parent link="l_larm"/>
    <child link="l_ufarm"/>
    <origin xyz="0 -0.29955 -0.00921" rpy="0 3.14159 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.011" upper="3.011" effort="25" velocity="10"/>
  </joint>
  <joint name="l_arm_mwx" type="revolute">
    <parent link="l_ufarm"/>
    <child link="l_lfarm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.7628" upper="1.7628" effort="25" velocity="10"/>
  </joint>
  <joint name="l_arm_lwy" type="revolute">
    <parent link="l_lfarm"/>
    <child link="l_hand"/>
    <origin xyz="0 0 0" rpy="0 3.14159 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.9671" upper="2.9671" effort="25" velocity="10"/>
  </joint>
  <joint name="neck_ay" type="revolute">
    <parent link="utorso"/>
    <child link="head"/>
    <origin xyz="0.2546 0 0.6215" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.602139" upper="1.14319" effort="25" velocity="6.28"/>
  </joint>
  <joint name="r_arm_shz" type="revolute">
    <parent link="utorso"/>
    <child link="r_clav"/>
    <origin xyz="0.1406 -0.2256 0.4776" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.785398" upper="1.5708" effort="87" velocity="12"/>
  </joint>
  <joint name="r_arm_shx" type="revolute">
    <parent link="r_clav"/>
    <child link="r_scap"/>
    <origin xyz="0 -0.11 -0.245" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.5708" upper="1.5708" effort="99" velocity="12"/>
  </joint>
  <joint name="r_arm_ely" type="revolute">
    <parent link="r_scap"/>
    <child link="r_uarm"/>
    <origin xyz="0 -0.187 -0.016" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="3.14159" effort="63" velocity="12"/>
  </joint>
  <joint name="r_arm_elx" type="revolute">
    <parent link="r_uarm"/>
    <child link="r_larm"/>
    <origin xyz="0 -0.119 0.0092" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.35619" upper="0" effort="112" velocity="12"/>
  </joint>
  <joint name="r_arm_uwy" type="revolute">
    <parent link="r_larm"/>
    <child link="r_ufarm"/>
    <origin xyz="0 -0.29955 -0.00921" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.011" upper="3.011" effort="25" velocity="10"/>
  </joint>
  <joint name="r_arm_mwx" type="revolute">
    <parent link="r_ufarm"/>
    <child link="r_lfarm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.7628" upper="1.7628" effort="25" velocity="10"/>
  </joint>
  <joint name="r_arm_lwy" type="revolute">
    <parent link="r_lfarm"/>
    <child link="r_hand"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.9671" upper="2.9671" effort="25" velocity="10"/>
  </joint>
  <joint name="l_leg_hpz" type="revolute">
    <parent link="pelvis"/>
    <child link="l_uglut"/>
    <origin xyz="0 0.089 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.174358" upper="0.786794" effort="275" velocity="12"/>
  </joint>
  <joint name="l_leg_hpx" type="revolute">
    <parent link="l_uglut"/>
    <child link="l_lglut"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.523599" upper="0.523599" effort="530" velocity="12"/>
  </joint>
  <joint name="l_leg_hpy" type="revolute">
    <parent link="l_lglut"/>
    <child link="l_uleg"/>
    <origin xyz="0.05 0.0225 -0.066" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.61234" upper="0.65764" effort="840" velocity="12"/>
  </joint>
  <joint name="l_leg_kny" type="revolute">
    <parent link="l_uleg"/>
    <child link="l_lleg"/>
    <origin xyz="-0.05 0 -0.374" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.35637" effort="890" velocity="12"/>
  </joint>
  <joint name="l_leg_aky" type="revolute">
    <parent link="l_lleg"/>
    <child link="l_talus"/>
    <origin xyz="0 0 -0.422" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="0.7" effort="740" velocity="12"/>
  </joint>
  <joint name="l_leg_akx" type="revolute">
    <parent link="l_talus"/>
    <child link="l_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.8" upper="0.8" effort="360" velocity="12"/>
  </joint>
  <joint name="r_leg_hpz" type="revolute">
    <parent link="pelvis"/>
    <child link="r_uglut"/>
    <origin xyz="0 -0.089 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.786794" upper="0.174358" effort="275" velocity="12"/>
  </joint>
  <joint name="r_leg_hpx" type="revolute">
    <parent link="r_uglut"/>
    <child link="r_lglut"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.523599" upper="0.523599" effort="530" velocity="12"/>
  </joint>
  <joint name="r_leg_hpy" type="revolute">
    <parent link="r_lglut"/>
    <child link="r_uleg"/>
    <origin xyz="0.05 -0.0225 -0.066" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.61234" upper="0.65764" effort="840" velocity="12"/>
  </joint>
  <joint name="r_leg_kny" type="revolute">
    <parent link="r_uleg"/>
    <child link="r_lleg"/>
    <origin xyz="-0.05 0 -0.374" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.35637" effort="890" velocity="12"/>
  </joint>
  <joint name="r_leg_aky" type="revolute">
    <parent link="r_lleg"/>
    <child link="r_talus"/>
    <origin xyz="0 0 -0.422" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="0.7" effort="740" velocity="12"/>
  </joint>
  <joint name="r_leg_akx" type="revolute">
    <parent link="r_talus"/>
    <child link="r_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.8" upper="0.8" effort="360" velocity="12"/>
  </joint>
</robot>
