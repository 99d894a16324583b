<?xml version="1.0" ?>
<!-- From ros-industrial/motoman (motoman_gp50_support/urdf/gp50_macro.xacro, commit 433be15f6a27), BSD licence.
     Expanded for cellctl's tests: prefix "" substituted, the material macros and the include
     of common materials removed, ${radians(d)} and ${pi} evaluated (10 decimals); nothing else changed. -->
<robot name="motoman_gp50">
  <!-- link list -->
    <link name="base_link">
        <visual>
            <geometry>
                <mesh filename="package://motoman_gp50_support/meshes/gp50/visual/base_link.stl"/>
            </geometry>
            </visual>
        <collision>
            <geometry>
                <mesh filename="package://motoman_gp50_support/meshes/gp50/collision/base_link.stl"/>
            </geometry>
        </collision>
    </link>
    <link name="link_1_s">
        <visual>
            <geometry>
                <mesh filename="package://motoman_gp50_support/meshes/gp50/visual/link_1_s.stl"/>
            </geometry>
            </visual>
        <collision>
            <geometry>
                <mesh filename="package://motoman_gp50_support/meshes/gp50/collision/link_1_s.stl"/>
            </geometry>
        </collision>
    </link>
    <link name="link_2_l">
        <visual>
            <geometry>
                <mesh filename="package://motoman_gp50_support/meshes/gp50/visual/link_2_l.stl"/>
            </geometry>
            </visual>
        <collision>
            <geometry>
                <mesh filename="package://motoman_gp50_support/meshes/gp50/collision/link_2_l.stl"/>
            </geometry>
        </collision>
    </link>
    <link name="link_3_u">
        <visual>
            <geometry>
                <mesh filename="package://motoman_gp50_support/meshes/gp50/visual/link_3_u.stl"/>
            </geometry>
            </visual>
        <collision>
            <geometry>
                <mesh filename="package://motoman_gp50_support/meshes/gp50/collision/link_3_u.stl"/>
            </geometry>
        </collision>
    </link>
    <link name="link_4_r">
        <visual>
            <geometry>
                <mesh filename="package://motoman_gp50_support/meshes/gp50/visual/link_4_r.stl"/>
            </geometry>
            </visual>
        <collision>
            <geometry>
                <mesh filename="package://motoman_gp50_support/meshes/gp50/collision/link_4_r.stl"/>
            </geometry>
        </collision>
    </link>
    <link name="link_5_b">
        <visual>
            <geometry>
                <mesh filename="package://motoman_gp50_support/meshes/gp50/visual/link_5_b.stl"/>
            </geometry>
            </visual>
        <collision>
            <geometry>
                <mesh filename="package://motoman_gp50_support/meshes/gp50/collision/link_5_b.stl"/>
            </geometry>
        </collision>
    </link>
    <link name="link_6_t">
        <visual>
            <geometry>
                <mesh filename="package://motoman_gp50_support/meshes/gp50/visual/link_6_t.stl"/>
            </geometry>
            </visual>
        <collision>
            <geometry>
                <mesh filename="package://motoman_gp50_support/meshes/gp50/collision/link_6_t.stl"/>
            </geometry>
        </collision>
    </link>
    <link name="tool0"/>
    <!-- end of link list -->

    <!-- joint list -->
    <joint name="joint_1_s" type="revolute">
        <parent link="base_link"/>
        <child link="link_1_s"/>
        <origin xyz="0 0 0.540" rpy="0 0 0" />
        <axis xyz="0 0 1" />
        <limit lower="-3.1415926536" upper="3.1415926536" effort="5516" velocity="3.1415926536"/>
    </joint>
    <joint name="joint_2_l" type="revolute">
        <parent link="link_1_s"/>
        <child link="link_2_l"/>
        <origin xyz="0.145 0 0" rpy="0 0 0" />
        <axis xyz="0 1 0" />
        <limit lower="-1.5707963268" upper="2.3561944902" effort="7060" velocity="3.1066860685"/>
    </joint>
    <joint name="joint_3_u" type="revolute">
        <parent link="link_2_l"/>
        <child link="link_3_u"/>
        <origin xyz="0 0 0.870" rpy="0 0 0" />
        <axis xyz="0 -1 0" />
        <limit lower="-1.3962634016" upper="3.5953782591" effort="3089" velocity="3.1066860685"/>
    </joint>
    <joint name="joint_4_r" type="revolute">
        <parent link="link_3_u"/>
        <child link="link_4_r"/>
        <origin xyz="0 0 0.210" rpy="0 0 0" />
        <axis xyz="-1 0 0" />
        <limit lower="-6.2831853072" upper="6.2831853072" effort="926" velocity="4.36332313"/>
    </joint>
    <joint name="joint_5_b" type="revolute">
        <parent link="link_4_r"/>
        <child link="link_5_b"/>
        <origin xyz="1.025 0 0" rpy="0 0 0" />
        <axis xyz="0 -1 0" />
        <limit lower="-2.181661565" upper="2.181661565" effort="794" velocity="4.36332313"/>
    </joint>
    <joint name="joint_6_t" type="revolute">
        <parent link="link_5_b"/>
        <child link="link_6_t"/>
        <origin xyz="0 0 0" rpy="0 0 0" />
        <axis xyz="-1 0 0" />
        <limit lower="-6.2831853072" upper="6.2831853072" effort="375" velocity="6.2831853072"/>
    </joint>
    <joint name="joint_6_t-tool0" type="fixed">
        <origin xyz="0.175 0 0" rpy="3.1415926 -1.570796 0"/>
        <parent link="link_6_t"/>
        <child link="tool0"/>
    </joint>
    <!-- end of joint list -->

    <!-- ROS base_link to Robot Manufacturer World Coordinates transform -->
    <link name="base" />
    <joint name="base_link-base" type="fixed">
        <origin xyz="0 0 0.540" rpy="0 0 0"/>
        <parent link="base_link"/>
        <child link="base"/>
    </joint>

  
</robot>
