# tdcr_demo: the demo robot of TDCR-Modeling (Rao, Peyron, Lilge, Burgner-Kahrs, "How to model
# tendon-driven continuum robots and benchmark modelling performance", Front. Robot. AI 2021;
# github.com/SvenLilge/tdcr-modeling). A rod-only file: `fuzzydsl experiment statics` reads it.
# Conventions: base at the origin, backbone along +z; tendon angles from +X about +Z.
name: tdcr_demo
description: >-
  Two 200 mm segments with 10 equally spaced disks each, six tendons at 10 mm pitch radius,
  NiTi backbone of 0.7 mm radius; no gravity, no friction.
gravity_m_per_s2: 0.0            # TDCR-Modeling's demo: no gravity
gravity_direction: [0.0, 0.0, -1.0]
rod:
  backbone:
    youngs_modulus_gpa: 54.0     # TDCR-Modeling demo: NiTi, E = 54 GPa
    shear_modulus_gpa: 20.76923076923077   # G = E / 2.6 (Poisson ratio 0.3), as the demo
    outer_radius_mm: 0.7         # solid rod of radius 0.7 mm
    inner_radius_mm: 0.0
    density_kg_per_m3: 0.0       # no gravity in the demo, so the masses do not matter
  # Not given by the demo (it has no disk geometry): any radius larger than the 10 mm pitch
  # radius; 12 mm is a usual disk for this pitch radius. Only used to check the routing.
  disk_radius_mm: 12.0
  # 10 disks 20 mm apart per segment (the last at the segment's end); RK4 with 2 steps per
  # disk interval keeps the tip within ~1e-3 mm of a converged adaptive integration.
  steps_per_disk: 2
  # TDCR-Modeling's CR model (its reference answers): where tendons 1-3 end, the rod's strains
  # jump by their force alone; tendons 4-6 kink there without loading the rod. The default,
  # continuous, would apply that kink's force too: up to ~1 mm at the tip on twisted shapes.
  tendon_termination: rod_jump
  sections:
    - {name: segment1, length_mm: 200.0, disks: 10, disk_mass_kg: 0.0}
    - {name: segment2, length_mm: 200.0, disks: 10, disk_mass_kg: 0.0}
  tendons:
    # tendons 1-3 end at the last disk of segment 1; 4-6 at the tip, through segment 1's disks
    - {name: t1, radius_mm: 10.0, angle_deg: 90.0, end_section: 0}
    - {name: t2, radius_mm: 10.0, angle_deg: -30.0, end_section: 0}
    - {name: t3, radius_mm: 10.0, angle_deg: -150.0, end_section: 0}
    - {name: t4, radius_mm: 10.0, angle_deg: 90.0, end_section: 1}
    - {name: t5, radius_mm: 10.0, angle_deg: -30.0, end_section: 1}
    - {name: t6, radius_mm: 10.0, angle_deg: -150.0, end_section: 1}
