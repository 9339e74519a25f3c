# cr3: the three-section cable-driven continuum robot of Liu, Zeng, Mohammad, Dong, Axinte
# (fuzzy logic controller for multi-section continuum robots), Section IV / Fig. 10.
# Conventions (frames, cable numbering, signs): fuzzydsl/robot/README.md.
# "paper:" marks values printed in the paper; every other value is a documented choice.
name: cr3
description: >-
  Three sections, 165 mm, 12.7 mm outer diameter, two DoF and four cables per section
  (12 cables), Vicon feedback of the tip and of each section end.

geometry:
  outer_diameter_mm: 12.7          # paper: 12.7 mm outer diameter
  # Not given. 12 holes on one circle (every cable runs through the base vertebrae) need
  # about 1 mm of wall outside a ~0.6 mm hole in a 6.35 mm outer radius: 5.0 mm.
  cable_hole_radius_mm: 5.0
  sections:
    # paper: 165 mm in total; the split is not given, so three equal sections of 55 mm.
    # hole_offset_deg (alpha, Fig. 2): not given. 12 holes equally spaced by 30 deg with no
    # hole on the X/Y axes (the paper's point that the actual cables are offset): the base
    # pattern starts at 15 deg, the middle at 45 deg, the tip at -15 deg (= 75 deg).
    # max_bending_deg: not given. 60 deg per section (5.2 mm of cable at r = 5 mm) is a
    # usual limit for vertebra sections of this slenderness. It also sets the workspace of
    # the Fig. 5 study (fuzzydsl experiment orientation-coupling), whose spread grows with
    # it: that command reports the sensitivity, and the paper's +-7.9 deg corresponds to
    # about this limit.
    # bending_stiffness_nmm_per_rad: not given. The backbone plus the 4 mm silicone rod of
    # the payload simulator; EI ~ 2.75e3 N mm^2 over 55 mm gives 50 N mm/rad, so bending a
    # section by 90 deg needs a tension difference of ~16 N at r = 5 mm.
    - name: base
      length_mm: 55.0
      hole_offset_deg: 15.0
      max_bending_deg: 60.0
      bending_stiffness_nmm_per_rad: 50.0
    - name: middle
      length_mm: 55.0
      hole_offset_deg: 45.0
      max_bending_deg: 60.0
      bending_stiffness_nmm_per_rad: 50.0
    - name: tip
      length_mm: 55.0
      hole_offset_deg: -15.0
      max_bending_deg: 60.0
      bending_stiffness_nmm_per_rad: 50.0

controller:
  # Not given. 100 Hz is a common Vicon rate and leaves the motors time to settle.
  period_s: 0.01
  gains:
    # paper, Section IV: k1 = k3 = k6 = k8 = 0.01, k2 = k4 = k7 = "k9" = 0.003; "k9" is a
    # misprint for k5 (Eq. 8 has k1..k8): base X/Y 0.01, base Z 0.003, middle X/Y 0.003,
    # middle Z 0.01. Deviation (issue 11, documented beside Table III in rules/cr3/flc.fz):
    # with the paper's gains the Z loop is ~10x slower than X/Y (a mm of middle-section cable
    # moves the tip ~2 mm in Z but ~20 mm in X/Y): a 5 mm Z step takes ~4 s to settle and
    # z-moving paths lag. Middle Z raised to k6 = k8 = 0.0175 (a 5 mm Z step settles in
    # ~2.6 s), base X/Y to k1 = k3 = 0.0125 so X/Y stays ahead of the Z block's cross-talk.
    # Base Z k2 = k4 = 0.005 (paper 0.003): with the Z terms yielding to the X/Y error
    # (FlcSettings.z_yield_mm) the base's larger Z share no longer swings the tip sideways
    # (without the yield it did, by up to 5 mm), and z-moving paths lag a little less. Mean
    # over sensor-noise seeds 0-2, PCC plant: circle 0.129 -> 0.125 mm, dual loop 0.128 ->
    # 0.127, a 3-waypoint random path (seed 2, z 4 mm) 0.181 -> 0.170; Cosserat plant: circle
    # 0.133 -> 0.128. Other random paths change within the seed spread (+-0.02 mm). The cost:
    # more cable dither at a hold (z noise reaches the base, whose bend moves the tip sideways
    # most), so a hold slips past 0.3 mm a little more often (steps, README).
    # The Z terms' rate near the straight pose (where z moves with the bends squared) is not
    # raised here but on a persistent Z error only: FlcSettings.z_boost (control/README.md).
    k1: 0.0125
    k2: 0.005
    k3: 0.0125
    k4: 0.005
    k5: 0.003
    k6: 0.0175
    k7: 0.003
    k8: 0.0175
  # paper: "a tiny value" with delta5 < 0 and delta6 < 0 (category I of Table I). 0.02 mm of
  # cable is 0.23 deg of middle-section bending at r = 5 mm: well below the sensor noise.
  # Following a path, the signs are chosen so the middle bends towards the path's far side
  # (fuzzydsl/control/README.md); these signs stand where the path keeps within 1 mm of the axis.
  # Deviation (issue 15): the loop keeps the middle section's cable state at least this far
  # (at most 0.02 mm, FlcSettings.singularity_mm) from the singular straight pose, with its
  # sign, instead of only starting there: the paper's delta chooses the shape "at the initial
  # state or a singularity", and a state that decayed to zero never left it (exact centroid).
  delta5_mm: -0.02
  delta6_mm: -0.02

plant:
  # cosserat: the Cosserat-rod plant (sim/cosserat_plant.py) with the rod below: the shape
  # comes from mechanics, so the PCC baseline's model is not exact (issue 10; it meets the
  # paper's FLC figures, README). pcc: the constant-curvature plant (sim/plant.py), ~50x
  # faster: the fast tier (--set plant.model=pcc) for quick runs, tests and large studies.
  # Keys that only one model reads: `effects.elasticity: false` (rigid cables) is PCC-only;
  # the `rod:` section is read by cosserat only.
  model: cosserat
  effects:
    elasticity: true
    friction: true
    backlash: true
    misalignment: true
    tip_load: true
  # Not given. A 7x7 stainless rope of ~0.36 mm (EA ~ 7.5 kN) over ~0.5 m from capstan to
  # anchor: 15 N/mm. The actuation run is much longer than the 165 mm robot, so one value
  # serves all 12 cables.
  cable_stiffness_n_per_mm: 15.0
  # Not given. With 8 N the outer cables stay taut over the whole 60 deg workspace (they
  # go slack beyond ~100 deg of a single section) but slacken in combined extreme bends.
  cable_pretension_n: 8.0
  # Not given. Play of a lead-screw/coupling drive per cable, reversal to reversal.
  backlash_mm: 0.1
  # Not given. Steel cable in aluminium/PTFE vertebra holes: 0.1. With the wrap angle below
  # the friction dead band is 2 mu psi T / k (sim/plant.py), ~0.2 mm at 8 N.
  friction_coefficient: 0.1
  # Not given. Turn of the cables through guides between the motors and the robot base.
  routing_wrap_deg: 90.0
  # Not given. Standard deviation of each hole's angle from its nominal place: +-0.1 mm of
  # drilling/assembly error on a 5 mm radius is ~1 deg.
  hole_misalignment_deg: 1.0
  gravity_m_per_s2: 9.81
  # Base frame. Not given; the paper calls Z the height that is largest when the robot is
  # straight, so the robot stands upright and gravity is -Z.
  gravity_direction: [0.0, 0.0, -1.0]
  tip_load:
    disturbance_mass_kg: 0.1       # paper: the 100 g disturbance of Section IV.B
    # No load by default; experiments schedule it, e.g.
    # --set 'plant.tip_load.events=[{mass_kg: 0.1, t_on_s: 20, t_off_s: 30}]'
    events: []

# The Cosserat-rod plant's rod (plant.model: cosserat). The paper gives none of these; the
# values keep the bending stiffness of the PCC plant above (EI ~ 2.7e3 N mm^2 per section).
rod:
  backbone:
    # Not given. The vertebrae of [22] bend about an elastic core; modelled as a NiTi rod
    # (E = 54 GPa, Poisson 0.3 so G = E / 2.6, 6450 kg/m^3, the values TDCR-Modeling uses for
    # NiTi) of 0.5 mm radius: EI = 2.65e3 N mm^2, stiff in extension and shear like a
    # vertebra chain. G follows E (poisson_ratio) so the robustness study can sample E alone.
    youngs_modulus_gpa: 54.0
    poisson_ratio: 0.3
    outer_radius_mm: 0.5
    density_kg_per_m3: 6450.0
    # paper: the 4 mm silicone rod (payload simulator) in the working channel. Silicone of
    # E ~ 3 MPa: EI = 3 MPa * pi 2^4 / 4 mm^4 = 38 N mm^2, GJ = 2 * (E / 3) * J: 25 N mm^2;
    # 1100 kg/m^3 * pi * (2 mm)^2 = 0.0138 kg/m.
    extra_bending_stiffness_nmm2: 38.0
    extra_torsion_stiffness_nmm2: 25.0
    extra_mass_kg_per_m: 0.0138
  # paper: 12.7 mm outer diameter.
  disk_radius_mm: 6.35
  # Not given. Five disks per section (11 mm apart) stand for the vertebrae; 1 g each
  # (an aluminium vertebra of 12.7 mm x ~3 mm with holes weighs ~0.6 g; two per disk).
  # One RK4 step per disk (15 steps): the tip is within 0.004 mm of a 10-steps-per-disk
  # integration even at 100 deg of bending with the 100 g load (far below the 0.15 mm sensor
  # noise), at half the cost of two.
  steps_per_disk: 1
  sections:
    - {name: base, disks: 5, disk_mass_kg: 0.001}
    - {name: middle, disks: 5, disk_mass_kg: 0.001}
    - {name: tip, disks: 5, disk_mass_kg: 0.001}

sensor:
  noise: true
  # paper: Vicon with 0.15 mm mean absolute error [26]; used as the per-axis standard
  # deviation of every marker (tip and section ends).
  position_noise_mm: 0.15
  # Not given. A marker cluster of ~25 mm baseline with 0.15 mm per marker: ~0.3 deg.
  orientation_noise_deg: 0.3
  # The FLC does not feed this noise raw into its errors (issue 11, a deviation: the paper
  # does): it averages the tip position exponentially and scales the errors down at a settled
  # hold (FlcSettings tip_filter*, hold_*; fuzzydsl/control/README.md, "The measured pose").

# Monte-Carlo robustness study (fuzzydsl experiment robustness): a family of cr3 robots
# (manufacturing spread, wear, payloads). Robot i of a study draws one value per entry, in
# this order, from its own random stream keyed by (seed, i); its hole errors and sensor noise
# come from streams keyed the same way. Each entry: name, key (any numeric key of this file,
# as for --set), range [low, high], distribution uniform | loguniform | normal (with sd, and
# mean defaulting to the file's value), models (plant.model values it applies to; empty =
# all). None of these ranges is given in the paper: each is a documented choice.
robustness:
  # A robot fails when it diverges or its path RMSE is above this: twice the paper's worst
  # hardware FLC figure (0.54 mm, dual loop), i.e. clearly worse than the controller can do.
  failure_rmse_mm: 1.0
  parameters:
    # Rope diameter, length of the actuation run and wear: half to twice the nominal 15 N/mm.
    - name: cable_stiffness
      key: plant.cable_stiffness_n_per_mm
      distribution: loguniform
      range: [7.5, 30.0]
    # From a preloaded ball-screw drive (0) to a worn coupling (3x the nominal 0.1 mm).
    - name: backlash
      key: plant.backlash_mm
      range: [0.0, 0.3]
    # PTFE-lined (0.05) to dry aluminium holes (0.2), nominal 0.1.
    - name: friction
      key: plant.friction_coefficient
      range: [0.05, 0.2]
    # Standard deviation of each hole's angle: precision-drilled (0) to +-0.2 mm on 5 mm (2 deg).
    - name: hole_misalignment
      key: plant.hole_misalignment_deg
      range: [0.0, 2.0]
    # Motion capture from a well-calibrated Vicon (0.05 mm) to twice the paper's 0.15 mm.
    - name: position_noise
      key: sensor.position_noise_mm
      range: [0.05, 0.3]
    - name: orientation_noise
      key: sensor.orientation_noise_deg
      range: [0.1, 0.6]
    # A payload carried for the whole run: none up to the paper's 100 g disturbance mass.
    - name: tip_mass
      key: plant.tip_load.payload_kg
      range: [0.0, 0.1]
    # The Cosserat plant's material (plant.model: cosserat; the PCC plant has no rod).
    # Friction above applies to both plants (the Cosserat plant's capstan law at the disks).
    # Superelastic NiTi: the apparent modulus of wire from different suppliers and lots
    # spans ~40-75 GPa (austenite 75-83, martensite 28-41 GPa in NiTi datasheets); 54 GPa
    # (TDCR-Modeling's value) as the mean, truncated to [40, 70].
    - name: youngs_modulus
      key: rod.backbone.youngs_modulus_gpa
      distribution: normal
      sd: 6.0
      range: [40.0, 70.0]
      models: [cosserat]
    # NiTi ~0.33 (datasheets); 0.28-0.36 covers metals of the kind (sets G = E / (2 (1 + nu))).
    - name: poisson_ratio
      key: rod.backbone.poisson_ratio
      range: [0.28, 0.36]
      models: [cosserat]
    # The silicone payload rod: Shore 20A-70A silicone has E ~ 0.8-6 MPa, i.e. EI = E pi 2^4 / 4
    # = 10-75 N mm^2 for the 4 mm rod (nominal 38, E = 3 MPa).
    - name: payload_rod_bending
      key: rod.backbone.extra_bending_stiffness_nmm2
      distribution: loguniform
      range: [10.0, 75.0]
      models: [cosserat]
