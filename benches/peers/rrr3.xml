<!-- The paper's planar 3-RRR (Nasa & Bandyopadhyay, section 5; rrr3 docs/model.md §1.2) in MJCF.
     Tree: three 2-link legs from the base pivots; the platform hangs from leg 1's distal end
     (joint alpha at vertex p1); two `connect` equality constraints close legs 2 and 3 on the
     platform's vertices p2, p3 (site pairs, so the closure is exact wherever the state is
     put). Every joint is a hinge about z, so all angles are relative (phi_i - theta_i,
     alpha - phi1). The plane is horizontal: no gravity; no geoms, so no contacts. Links are
     uniform (mass centre at mid-length), the platform's mass centre is its centroid; the x, y
     moments of inertia equal the z one (they do not enter planar motion). The three motors
     drive the proximal hinges theta1..theta3. -->
<mujoco model="rrr3-paper">
  <compiler angle="radian"/>
  <option gravity="0 0 0" timestep="1e-4" integrator="RK4"/>
  <worldbody>
    <body name="active1" pos="0 0 0">
      <joint name="theta1" type="hinge" axis="0 0 1"/>
      <inertial pos="0.125 0 0" mass="0.468" diaginertia="0.0024 0.0024 0.0024"/>
      <body name="passive1" pos="0.25 0 0">
        <joint name="phi1" type="hinge" axis="0 0 1"/>
        <inertial pos="0.08333333333333333 0 0" mass="0.312" diaginertia="0.0007 0.0007 0.0007"/>
        <body name="platform" pos="0.16666666666666666 0 0">
          <joint name="alpha" type="hinge" axis="0 0 1"/>
          <inertial pos="0.0675 0.038971143170299746 0" mass="0.234" diaginertia="0.0003 0.0003 0.0003"/>
          <site name="p2" pos="0.135 0 0"/>
          <site name="p3" pos="0.0675 0.11691342951089922 0"/>
        </body>
      </body>
    </body>
    <body name="active2" pos="0.54 0 0">
      <joint name="theta2" type="hinge" axis="0 0 1"/>
      <inertial pos="0.125 0 0" mass="0.468" diaginertia="0.0024 0.0024 0.0024"/>
      <body name="passive2" pos="0.25 0 0">
        <joint name="phi2" type="hinge" axis="0 0 1"/>
        <inertial pos="0.08333333333333333 0 0" mass="0.312" diaginertia="0.0007 0.0007 0.0007"/>
        <site name="tip2" pos="0.16666666666666666 0 0"/>
      </body>
    </body>
    <body name="active3" pos="0.27 0.4676537180435969 0">
      <joint name="theta3" type="hinge" axis="0 0 1"/>
      <inertial pos="0.125 0 0" mass="0.468" diaginertia="0.0024 0.0024 0.0024"/>
      <body name="passive3" pos="0.25 0 0">
        <joint name="phi3" type="hinge" axis="0 0 1"/>
        <inertial pos="0.08333333333333333 0 0" mass="0.312" diaginertia="0.0007 0.0007 0.0007"/>
        <site name="tip3" pos="0.16666666666666666 0 0"/>
      </body>
    </body>
  </worldbody>
  <equality>
    <connect name="close2" site1="p2" site2="tip2"/>
    <connect name="close3" site1="p3" site2="tip3"/>
  </equality>
  <actuator>
    <motor name="tau1" joint="theta1"/>
    <motor name="tau2" joint="theta2"/>
    <motor name="tau3" joint="theta3"/>
  </actuator>
</mujoco>
