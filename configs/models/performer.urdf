<?xml version="1.0"?>
<!-- wavefit performer: 1.75 m, 75 kg adult male, 32 revolute joints + floating pelvis. Generated; see configs/README.md. -->
<!-- Frames: every link frame is parallel to the pelvis frame at q = 0 (X forward, Y left, Z up); no joint has an rpy. -->
<!-- Home pose q = 0: upright, legs straight and parallel (feet pointing +X, soles 0.928 m below the pelvis origin),
     arms hanging straight at the sides with the palms facing the thighs (forearm mid-way between pronation and supination, thumbs forward). -->
<!-- Sign conventions: flexion, adduction, internal rotation, pronation, ulnar deviation, dorsiflexion and inversion are positive;
     lumbar/neck: flexion (bend forward) positive, bending positive = to the right, rotation positive = turn to the left. -->
<robot name="wavefit_performer">
  <link name="pelvis">
    <inertial>
      <origin xyz="-0.02 0 0.057" rpy="0 0 0"/>
      <mass value="8.3775"/>
      <inertia ixx="0.05451" ixy="0" ixz="0" iyy="0.06791" iyz="0" izz="0.06187"/>
    </inertial>
  </link>
  <link name="lumbar_1"/>  <!-- massless intermediate link of a multi-DOF joint -->
  <link name="lumbar_2"/>  <!-- massless intermediate link of a multi-DOF joint -->
  <link name="thorax">
    <inertial>
      <origin xyz="0.02 0 0.218" rpy="0 0 0"/>
      <mass value="24.2175"/>
      <inertia ixx="0.42363" ixy="0" ixz="0" iyy="0.50169" iyz="0" izz="0.24773"/>
    </inertial>
  </link>
  <link name="neck_1"/>  <!-- massless intermediate link of a multi-DOF joint -->
  <link name="neck_2"/>  <!-- massless intermediate link of a multi-DOF joint -->
  <link name="head">
    <inertial>
      <origin xyz="0.02 0 0.175" rpy="0 0 0"/>
      <mass value="5.205"/>
      <inertia ixx="0.03071" ixy="0" ixz="0" iyy="0.02847" iyz="0" izz="0.02115"/>
    </inertial>
  </link>
  <link name="l_shoulder_1"/>  <!-- massless intermediate link of a multi-DOF joint -->
  <link name="l_shoulder_2"/>  <!-- massless intermediate link of a multi-DOF joint -->
  <link name="l_humerus">
    <inertial>
      <origin xyz="0 0 -0.1645" rpy="0 0 0"/>
      <mass value="2.0325"/>
      <inertia ixx="0.01195" ixy="0" ixz="0" iyy="0.01341" iyz="0" izz="0.00412"/>
    </inertial>
  </link>
  <link name="l_ulna"/>  <!-- massless intermediate link of a multi-DOF joint -->
  <link name="l_forearm">
    <inertial>
      <origin xyz="0 0 -0.1212" rpy="0 0 0"/>
      <mass value="1.215"/>
      <inertia ixx="0.00599" ixy="0" ixz="0" iyy="0.00650" iyz="0" izz="0.00125"/>
    </inertial>
  </link>
  <link name="l_wrist_1"/>  <!-- massless intermediate link of a multi-DOF joint -->
  <link name="l_hand">
    <inertial>
      <origin xyz="0 0 -0.0687" rpy="0 0 0"/>
      <mass value="0.4575"/>
      <inertia ixx="0.00091" ixy="0" ixz="0" iyy="0.00137" iyz="0" izz="0.00056"/>
    </inertial>
  </link>
  <link name="l_hip_1"/>  <!-- massless intermediate link of a multi-DOF joint -->
  <link name="l_hip_2"/>  <!-- massless intermediate link of a multi-DOF joint -->
  <link name="l_femur">
    <inertial>
      <origin xyz="0 0 -0.1736" rpy="0 0 0"/>
      <mass value="10.62"/>
      <inertia ixx="0.20666" ixy="0" ixz="0" iyy="0.20666" iyz="0" izz="0.04239"/>
    </inertial>
  </link>
  <link name="l_tibia">
    <inertial>
      <origin xyz="0 0 -0.1944" rpy="0 0 0"/>
      <mass value="3.2475"/>
      <inertia ixx="0.03828" ixy="0" ixz="0" iyy="0.04014" iyz="0" izz="0.00655"/>
    </inertial>
  </link>
  <link name="l_talus"/>  <!-- massless intermediate link of a multi-DOF joint -->
  <link name="l_foot">
    <inertial>
      <origin xyz="0.05 0 -0.035" rpy="0 0 0"/>
      <mass value="1.0275"/>
      <inertia ixx="0.00107" ixy="0" ixz="0" iyy="0.00459" iyz="0" izz="0.00417"/>
    </inertial>
  </link>
  <link name="r_shoulder_1"/>  <!-- massless intermediate link of a multi-DOF joint -->
  <link name="r_shoulder_2"/>  <!-- massless intermediate link of a multi-DOF joint -->
  <link name="r_humerus">
    <inertial>
      <origin xyz="0 0 -0.1645" rpy="0 0 0"/>
      <mass value="2.0325"/>
      <inertia ixx="0.01195" ixy="0" ixz="0" iyy="0.01341" iyz="0" izz="0.00412"/>
    </inertial>
  </link>
  <link name="r_ulna"/>  <!-- massless intermediate link of a multi-DOF joint -->
  <link name="r_forearm">
    <inertial>
      <origin xyz="0 0 -0.1212" rpy="0 0 0"/>
      <mass value="1.215"/>
      <inertia ixx="0.00599" ixy="0" ixz="0" iyy="0.00650" iyz="0" izz="0.00125"/>
    </inertial>
  </link>
  <link name="r_wrist_1"/>  <!-- massless intermediate link of a multi-DOF joint -->
  <link name="r_hand">
    <inertial>
      <origin xyz="0 0 -0.0687" rpy="0 0 0"/>
      <mass value="0.4575"/>
      <inertia ixx="0.00091" ixy="0" ixz="0" iyy="0.00137" iyz="0" izz="0.00056"/>
    </inertial>
  </link>
  <link name="r_hip_1"/>  <!-- massless intermediate link of a multi-DOF joint -->
  <link name="r_hip_2"/>  <!-- massless intermediate link of a multi-DOF joint -->
  <link name="r_femur">
    <inertial>
      <origin xyz="0 0 -0.1736" rpy="0 0 0"/>
      <mass value="10.62"/>
      <inertia ixx="0.20666" ixy="0" ixz="0" iyy="0.20666" iyz="0" izz="0.04239"/>
    </inertial>
  </link>
  <link name="r_tibia">
    <inertial>
      <origin xyz="0 0 -0.1944" rpy="0 0 0"/>
      <mass value="3.2475"/>
      <inertia ixx="0.03828" ixy="0" ixz="0" iyy="0.04014" iyz="0" izz="0.00655"/>
    </inertial>
  </link>
  <link name="r_talus"/>  <!-- massless intermediate link of a multi-DOF joint -->
  <link name="r_foot">
    <inertial>
      <origin xyz="0.05 0 -0.035" rpy="0 0 0"/>
      <mass value="1.0275"/>
      <inertia ixx="0.00107" ixy="0" ixz="0" iyy="0.00459" iyz="0" izz="0.00417"/>
    </inertial>
  </link>
  <joint name="lumbar_flexion" type="revolute">
    <parent link="pelvis"/>
    <child link="lumbar_1"/>
    <origin xyz="-0.03 0 0.14" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5236" upper="1.3090" velocity="10" effort="250"/>
  </joint>
  <joint name="lumbar_bending" type="revolute">
    <parent link="lumbar_1"/>
    <child link="lumbar_2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6109" upper="0.6109" velocity="10" effort="250"/>
  </joint>
  <joint name="lumbar_rotation" type="revolute">
    <parent link="lumbar_2"/>
    <child link="thorax"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.7854" upper="0.7854" velocity="10" effort="150"/>
  </joint>
  <joint name="neck_flexion" type="revolute">
    <parent link="thorax"/>
    <child link="neck_1"/>
    <origin xyz="0.01 0 0.397" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.0472" upper="1.2217" velocity="10" effort="50"/>
  </joint>
  <joint name="neck_bending" type="revolute">
    <parent link="neck_1"/>
    <child link="neck_2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.7854" upper="0.7854" velocity="10" effort="50"/>
  </joint>
  <joint name="neck_rotation" type="revolute">
    <parent link="neck_2"/>
    <child link="head"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.3963" upper="1.3963" velocity="10" effort="30"/>
  </joint>
  <joint name="l_shoulder_flexion" type="revolute">
    <parent link="thorax"/>
    <child link="l_shoulder_1"/>
    <origin xyz="0.02 0.175 0.327" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.0472" upper="3.1416" velocity="20" effort="120"/>
  </joint>
  <joint name="l_shoulder_adduction" type="revolute">
    <parent link="l_shoulder_1"/>
    <child link="l_shoulder_2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-3.1416" upper="0.7854" velocity="20" effort="120"/>
  </joint>
  <joint name="l_shoulder_rotation" type="revolute">
    <parent link="l_shoulder_2"/>
    <child link="l_humerus"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-1.5708" upper="1.5708" velocity="20" effort="80"/>
  </joint>
  <joint name="l_elbow_flexion" type="revolute">
    <parent link="l_humerus"/>
    <child link="l_ulna"/>
    <origin xyz="0 0 -0.285" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.0873" upper="2.6180" velocity="20" effort="80"/>
  </joint>
  <joint name="l_forearm_pronation" type="revolute">
    <parent link="l_ulna"/>
    <child link="l_forearm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-1.5708" upper="1.5708" velocity="20" effort="15"/>
  </joint>
  <joint name="l_wrist_flexion" type="revolute">
    <parent link="l_forearm"/>
    <child link="l_wrist_1"/>
    <origin xyz="0 0 -0.265" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-1.2217" upper="1.3963" velocity="20" effort="20"/>
  </joint>
  <joint name="l_wrist_deviation" type="revolute">
    <parent link="l_wrist_1"/>
    <child link="l_hand"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.4363" upper="0.6109" velocity="20" effort="20"/>
  </joint>
  <joint name="l_hip_flexion" type="revolute">
    <parent link="pelvis"/>
    <child link="l_hip_1"/>
    <origin xyz="0 0.085 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.5236" upper="2.2689" velocity="20" effort="300"/>
  </joint>
  <joint name="l_hip_adduction" type="revolute">
    <parent link="l_hip_1"/>
    <child link="l_hip_2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.8727" upper="0.5236" velocity="20" effort="300"/>
  </joint>
  <joint name="l_hip_rotation" type="revolute">
    <parent link="l_hip_2"/>
    <child link="l_femur"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-0.8727" upper="0.7854" velocity="20" effort="150"/>
  </joint>
  <joint name="l_knee_flexion" type="revolute">
    <parent link="l_femur"/>
    <child link="l_tibia"/>
    <origin xyz="0 0 -0.424" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.0873" upper="2.6180" velocity="20" effort="300"/>
  </joint>
  <joint name="l_ankle_dorsiflexion" type="revolute">
    <parent link="l_tibia"/>
    <child link="l_talus"/>
    <origin xyz="0 0 -0.436" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.9599" upper="0.5236" velocity="20" effort="250"/>
  </joint>
  <joint name="l_ankle_inversion" type="revolute">
    <parent link="l_talus"/>
    <child link="l_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.4363" upper="0.6109" velocity="20" effort="60"/>
  </joint>
  <joint name="r_shoulder_flexion" type="revolute">
    <parent link="thorax"/>
    <child link="r_shoulder_1"/>
    <origin xyz="0.02 -0.175 0.327" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.0472" upper="3.1416" velocity="20" effort="120"/>
  </joint>
  <joint name="r_shoulder_adduction" type="revolute">
    <parent link="r_shoulder_1"/>
    <child link="r_shoulder_2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.1416" upper="0.7854" velocity="20" effort="120"/>
  </joint>
  <joint name="r_shoulder_rotation" type="revolute">
    <parent link="r_shoulder_2"/>
    <child link="r_humerus"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5708" upper="1.5708" velocity="20" effort="80"/>
  </joint>
  <joint name="r_elbow_flexion" type="revolute">
    <parent link="r_humerus"/>
    <child link="r_ulna"/>
    <origin xyz="0 0 -0.285" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.0873" upper="2.6180" velocity="20" effort="80"/>
  </joint>
  <joint name="r_forearm_pronation" type="revolute">
    <parent link="r_ulna"/>
    <child link="r_forearm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5708" upper="1.5708" velocity="20" effort="15"/>
  </joint>
  <joint name="r_wrist_flexion" type="revolute">
    <parent link="r_forearm"/>
    <child link="r_wrist_1"/>
    <origin xyz="0 0 -0.265" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.2217" upper="1.3963" velocity="20" effort="20"/>
  </joint>
  <joint name="r_wrist_deviation" type="revolute">
    <parent link="r_wrist_1"/>
    <child link="r_hand"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.4363" upper="0.6109" velocity="20" effort="20"/>
  </joint>
  <joint name="r_hip_flexion" type="revolute">
    <parent link="pelvis"/>
    <child link="r_hip_1"/>
    <origin xyz="0 -0.085 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.5236" upper="2.2689" velocity="20" effort="300"/>
  </joint>
  <joint name="r_hip_adduction" type="revolute">
    <parent link="r_hip_1"/>
    <child link="r_hip_2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.8727" upper="0.5236" velocity="20" effort="300"/>
  </joint>
  <joint name="r_hip_rotation" type="revolute">
    <parent link="r_hip_2"/>
    <child link="r_femur"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8727" upper="0.7854" velocity="20" effort="150"/>
  </joint>
  <joint name="r_knee_flexion" type="revolute">
    <parent link="r_femur"/>
    <child link="r_tibia"/>
    <origin xyz="0 0 -0.424" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.0873" upper="2.6180" velocity="20" effort="300"/>
  </joint>
  <joint name="r_ankle_dorsiflexion" type="revolute">
    <parent link="r_tibia"/>
    <child link="r_talus"/>
    <origin xyz="0 0 -0.436" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.9599" upper="0.5236" velocity="20" effort="250"/>
  </joint>
  <joint name="r_ankle_inversion" type="revolute">
    <parent link="r_talus"/>
    <child link="r_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.4363" upper="0.6109" velocity="20" effort="60"/>
  </joint>
</robot>
