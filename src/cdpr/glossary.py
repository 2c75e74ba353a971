"""Glossary: the thesis's symbols and the names used in the code (one place; docs/conventions.md).

=================  ==========================  =========================================  =========
thesis             code                        meaning                                    unit
=================  ==========================  =========================================  =========
tau                tension                     cable tension, >= 0 (cables only pull)     N
c                  torque                      motor torque on the drum                   N m
r_r                drum_radius                 drum radius                                m
I_r                drum_inertia                drum (and rotor) inertia                   kg m^2
alpha              drum angular acceleration   -l_ddot / r, positive reeling cable in     rad/s^2
beta               drum angular velocity       -l_dot / r                                 rad/s
(none)             speed_max                   motor speed limit on ``|beta|``            rad/s
(none)             friction_coulomb            Coulomb friction torque at the drum        N m
(none)             friction_viscous            viscous friction coefficient at the drum   N m s/rad
m_OT               mass (platform.mass)        platform mass                              kg
I_OT               inertia (platform.inertia)  platform inertia tensor about the CoM      kg m^2
S                  structure_matrix            columns [u_i ; r_i x u_i], w = S tau       -, m
J                  jacobian                    -S^T, l_dot = J twist                      -, m
b                  centripetal_term            velocity part of l_ddot                    m/s^2
u_i                unit_vectors                attachment point -> anchor                 -
z_i, l_i           cable_lengths               straight cable length                      m
k                  velocity_ratios             drum speed / platform speed on a line      rad/m
m_rid              reduced_mass                m + sum I_i k_i^2                          kg
dm_rid/dx_d        reduced_mass_derivative     2 sum I_i k_i dk_i/dx_d                    kg/m
a_d, v_d, x_d      accel, speed, s             motion along the direction d               SI
tau_p, tau_o       particular, homogeneous     pseudoinverse and null-space parts         N
[ker(S)] gamma     null_space @ gamma          homogeneous (null-space) tension           N
Q                  torque_matrix               c = Q tau + q(v) at zero angular motion    m
OT                 platform                    organo terminale, end effector             -
=================  ==========================  =========================================  =========
"""
