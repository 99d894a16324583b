<?xml version="1.0" ?>
<!-- From ros-industrial/motoman (motoman_mh12_support/urdf/mh12_macro.xacro, commit 433be15f6a27), BSD licence.
     Expanded for cellctl's tests: prefix "" substituted, the material macros and the include
     of common materials removed; nothing else changed. -->
<robot name="motoman_mh12">
<!-- link list -->
    <link name="base_link">
        <visual>
            <geometry>
                <mesh filename="package://motoman_mh12_support/meshes/visual/mh12_base_link.stl"/>
            </geometry>
            </visual>
        <collision>
            <geometry>
                <mesh filename="package://motoman_mh12_support/meshes/collision/mh12_base_link.stl"/>
            </geometry>
        </collision>
    </link>
    <link name="link_1_s">
        <visual>
            <geometry>
                <mesh filename="package://motoman_mh12_support/meshes/visual/mh12_link_1_s.stl"/>
            </geometry>
            </visual>
        <collision>
            <geometry>
                <mesh filename="package://motoman_mh12_support/meshes/collision/mh12_link_1_s.stl"/>
            </geometry>
        </collision>
    </link>
    <link name="link_2_l">
        <visual>
            <geometry>
                <mesh filename="package://motoman_mh12_support/meshes/visual/mh12_link_2_l.stl"/>
            </geometry>
            </visual>
        <collision>
            <geometry>
                <mesh filename="package://motoman_mh12_support/meshes/collision/mh12_link_2_l.stl"/>
            </geometry>
        </collision>
    </link>
    <link name="link_3_u">
        <visual>
            <geometry>
                <mesh filename="package://motoman_mh12_support/meshes/visual/mh12_link_3_u.stl"/>
            </geometry>
            </visual>
        <collision>
            <geometry>
                <mesh filename="package://motoman_mh12_support/meshes/collision/mh12_link_3_u.stl"/>
            </geometry>
        </collision>
    </link>
    <link name="link_4_r">
        <visual>
            <geometry>
                <mesh filename="package://motoman_mh12_support/meshes/visual/mh12_link_4_r.stl"/>
            </geometry>
            </visual>
        <collision>
            <geometry>
                <mesh filename="package://motoman_mh12_support/meshes/collision/mh12_link_4_r.stl"/>
            </geometry>
        </collision>
    </link>
    <link name="link_5_b">
        <visual>
            <geometry>
                <mesh filename="package://motoman_mh12_support/meshes/visual/mh12_link_5_b.stl"/>
            </geometry>
            </visual>
        <collision>
            <geometry>
                <mesh filename="package://motoman_mh12_support/meshes/collision/mh12_link_5_b.stl"/>
            </geometry>
        </collision>
    </link>
    <link name="link_6_t">
        <visual>
            <geometry>
                <mesh filename="package://motoman_mh12_support/meshes/visual/mh12_link_6_t.stl"/>
            </geometry>
            </visual>
        <collision>
            <geometry>
                <mesh filename="package://motoman_mh12_support/meshes/collision/mh12_link_6_t.stl"/>
            </geometry>
        </collision>
    </link>
    <link name="tool0"/>
    <!-- end of link list -->

    <!-- joint list -->
    <joint name="joint_1_s" type="revolute">
        <parent link="base_link"/>
        <child link="link_1_s"/>
        <origin xyz="0 0 0.450" rpy="0 0 0" />
        <axis xyz="0 0 1" />
    <limit  lower="-2.9670" upper="2.9670" effort="648.27" velocity="3.8397" />
    </joint>
    <joint name="joint_2_l" type="revolute">
        <parent link="link_1_s"/>
        <child link="link_2_l"/>
        <origin xyz="0.155 0 0" rpy="0 0 0" />
        <axis xyz="0 1 0" />
        <limit lower="-1.5708" upper="2.7052" effort="874.65" velocity="3.4906"/>
    </joint>
    <joint name="joint_3_u" type="revolute">
        <parent link="link_2_l"/>
        <child link="link_3_u"/>
        <origin xyz="0 0 0.614" rpy="0 0 0" />
        <axis xyz="0 -1 0" />
        <limit lower="-1.4835" upper="2.6179" effort="257.25" velocity="3.8397"/>
    </joint>
    <joint name="joint_4_r" type="revolute">
        <parent link="link_3_u"/>
        <child link="link_4_r"/>
        <origin xyz="0.640 0 0.200" rpy="0 0 0" />
        <axis xyz="-1 0 0" />
        <limit lower="-3.1415" upper="3.1415" effort="74.97" velocity="7.1558"/>
    </joint>
    <joint name="joint_5_b" type="revolute">
        <parent link="link_4_r"/>
        <child link="link_5_b"/>
        <origin xyz="0 0 0" rpy="0 0 0" />
        <axis xyz="0 -1 0" />
        <limit lower="-2.3562" upper="2.3562" effort="44.69" velocity="7.1558"/>
    </joint>
    <joint name="joint_6_t" type="revolute">
        <parent link="link_5_b"/>
        <child link="link_6_t"/>
        <origin xyz="0 0 0" rpy="0 0 0" />
        <axis xyz="-1 0 0" />
        <limit lower="-6.2832" upper="6.2832" effort="14.80" velocity="10.6465"/>
    </joint>
    <joint name="joint_6_t-tool0" type="fixed">
        <origin xyz="0.100 0 0" rpy="3.1415926 -1.570796 0"/>
        <parent link="link_6_t"/>
        <child link="tool0"/>
    </joint>
    <!-- end of joint list -->

    <!-- ROS base_link to Robot Manufacturer World Coordinates transform -->
    <link name="base" />
    <joint name="base_link-base" type="fixed">
        <origin xyz="0 0 0.450" rpy="0 0 0"/>
        <parent link="base_link"/>
        <child link="base"/>
    </joint>

    
</robot>

