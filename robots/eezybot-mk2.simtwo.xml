<?xml version="1.0"?>
<!--
  The EEZYbotARM MK2 as the dissertation modelled it for SimTwo (its Annex A), reassembled.

  What was changed, and why:
  - The printed listing is split across pages: its fragments are joined here in order, and the
    stray closing tags of the page breaks are removed, so that this is one well-formed <robot>.
  - Solids are kept as printed: their IDs, masses (weighed on a balance, see its chapter 5),
    sizes and placements with the arm at HOME (upper arm upright, forearm level). The model
    faces -x; armc turns it 180 degrees about z when it loads it, so the arm faces +x.
  - The printed articulations do not connect every body (the parallelogram's links hang off
    different parents, and the forearm is not jointed to the upper arm at all). armc therefore
    takes the solids from this file and the joints from the robot description's geometry (the
    DH chain), lumping each solid into the link it moves with (see [twin] in the description).
    The articulations are kept below for reference.
-->
<robot>
  <defines>
    <const name='joint_height' value='0.050' />
    <const name='joint_radius' value='0.015' />
  </defines>

  <solids>
    <cuboid>
      <ID value='base' />
      <mass value='0.0874' /> <!-- 87.4 g -->
      <size x='0.142' y='0.088' z='0.055' />
      <pos x='0.027' y='0' z='0.0275' />
      <rot_deg x='0' y='0' z='0' />
    </cuboid>
    <cylinder>
      <ID value='hip' />
      <mass value='0.04142' /> <!-- 41.42 g -->
      <size radius='0.041' z='0.070' />
      <pos x='0' y='0' z='0.084' />
      <rot_deg x='0' y='0' z='0' />
    </cylinder>
    <cuboid>
      <ID value='varm' />
      <mass value='0.00567' /> <!-- 5.67 g -->
      <size x='0.075' y='0.010' z='0.030' />
      <pos x='0.02138' y='-0.017' z='0.08932' />
      <rot_deg x='0' y='6.83710716' z='0' />
    </cuboid>
    <cuboid>
      <ID value='link147' />
      <mass value='0.00436' /> <!-- 4.36 g -->
      <size x='0.013' y='0.0055' z='0.148' />
      <pos x='0.05473' y='-0.020' z='0.1595' />
      <rot_deg x='0' y='1.10787615' z='0' />
    </cuboid>
    <cuboid>
      <ID value='shoulder' />
      <mass value='0.02745' /> <!-- 27.45 g -->
      <size x='0.032' y='0.033' z='0.161' />
      <pos x='-0.00095' y='0.005' z='0.1565' />
      <rot_deg x='0' y='0' z='0' />
    </cuboid>
    <cuboid>
      <ID value='elbow' />
      <mass value='0.024' /> <!-- 24 g -->
      <size x='0.215' y='0.028' z='0.039' />
      <pos x='-0.04545' y='-0.00605' z='0.2375' />
      <rot_deg x='0' y='0' z='0' />
    </cuboid>
    <cuboid>
      <ID value='link135_angled' />
      <mass value='0.00453' /> <!-- 4.53 g -->
      <size x='0.013' y='0.0055' z='0.148' />
      <pos x='0.03731' y='0.03175' z='0.1795' />
      <rot_deg x='0' y='0.22897185' z='0' />
    </cuboid>
    <cuboid>
      <ID value='trialink' />
      <mass value='0.00774' /> <!-- 7.74 g -->
      <size x='0.084' y='0.020' z='0.040' />
      <pos x='0.000025' y='0.01872' z='0.2379' />
      <rot_deg x='0' y='7.72847118' z='0' />
    </cuboid>
    <cuboid>
      <ID value='link135' />
      <mass value='0.00414' /> <!-- 4.14 g -->
      <size x='0.1605' y='0.0055' z='0.013' />
      <pos x='-0.1066' y='0.016' z='0.25584' />
      <rot_deg x='0' y='0.22476793' z='0' />
    </cuboid>
    <cuboid>
      <ID value='trialink_front' />
      <mass value='0.00651' /> <!-- 6.51 g -->
      <size x='0.046' y='0.022' z='0.0415' />
      <pos x='-0.164' y='0.00145' z='0.24156' />
      <rot_deg x='0' y='1.10955061' z='0' />
    </cuboid>
  </solids>

  <articulations>
    <joint>
      <ID value='hip_joint' />
      <pos x='0' y='0' z='0.055' />
      <axis x='0' y='0' z='1' />
      <connect B1='hip' B2='base' />
      <type value='Hinge' />
    </joint>
    <joint>
      <ID value='elbow_joint' />
      <pos x='0' y='-0.04083' z='0.092' />
      <axis x='0' y='1' z='0' />
      <connect B1='varm' B2='hip' />
      <type value='Hinge' />
    </joint>
    <joint>
      <ID value='link147_connector' />
      <pos x='0.05438' y='-0.02275' z='0.09225' />
      <axis x='0' y='1' z='0' />
      <connect B1='link147' B2='varm' />
      <type value='Hinge' />
    </joint>
    <joint>
      <ID value='shoulder_joint' />
      <pos x='0' y='0' z='0.092' />
      <axis x='1' y='0' z='0' />
      <connect B1='shoulder' B2='hip' />
      <type value='Hinge' />
    </joint>
    <joint>
      <ID value='link135_connector' />
      <pos x='0.02734' y='0.02159' z='0.1968' />
      <axis x='0' y='1' z='0' />
      <connect B1='link135' B2='elbow' />
      <type value='Hinge' />
    </joint>
    <joint>
      <ID value='trialink_joint' />
      <pos x='0.04715' y='0.03063' z='0.1968' />
      <axis x='1' y='0' z='0' />
      <connect B1='trialink' B2='link135' />
      <type value='Hinge' />
    </joint>
    <joint>
      <ID value='trialink_front_joint' />
      <pos x='-0.11406' y='0.00689' z='0.2617' />
      <axis x='1' y='0' z='0' />
      <connect B1='trialink_front' B2='trialink' />
      <type value='Hinge' />
    </joint>
  </articulations>
</robot>
