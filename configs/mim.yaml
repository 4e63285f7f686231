# Representative MIM (Canadian Microgravity Vibration Isolation Mount).
# The MIM seed (NASA/TM-1999-208906) gives no numbers: every value below is "representative",
# chosen for an experiment-level isolator of the MIM class (tens of kg, a ~70-wire umbilical,
# +-1 cm rattlespace). Frame: stator frame S, origin at the flotor's home geometric center,
# z up out of the stator; all points with the flotor at home.
name: mim-representative
system: mim
units: si
description: Representative MIM flotor with one umbilical and eight Lorentz actuators.
sources:
  flotor: representative (experiment-level platform, ~20 kg)
  umbilical: representative (~70-wire bundle; soft, lightly damped)
  actuators: representative (MIM-class voice coils, ~2 N/A)
  sensors: representative (acceleration point at the sample location; filter corner 100 Hz)

flotor:
  mass: 20 kg                           # representative
  inertia: [[0.60, 0.01, 0.00],         # representative, kg m^2, about the mass center
            [0.01, 0.55, 0.00],
            [0.00, 0.00, 0.80]]
  mass_center: [0.005, -0.003, 0.030]   # representative: offset from the geometric center

umbilicals:
  - name: main                          # the single MIM umbilical (MIM seed eqs. 15-20)
    flotor_point: [0.15, 0.0, 0.0]      # representative F_u
    stator_point: [0.30, 0.0, 0.0]      # representative S_u
    frame: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
    stiffness: [8.0 N/m, 8.0 N/m, 12.0 N/m, 0.5 N*m/rad, 0.5 N*m/rad, 0.4 N*m/rad]  # representative
    damping: [0.8 N*s/m, 0.8 N*s/m, 1.0 N*s/m, 0.02 N*m*s/rad, 0.02 N*m*s/rad, 0.02 N*m*s/rad]
    bias_force: [0.01, 0.0, -0.02]      # representative, N, umbilical frame
    bias_moment: [0.0, 0.0, 0.0]

# Eight Lorentz actuators (MIM seed eq. 14: F = -I L l x B), magnets on the flotor at B_i.
# Layout representative, full 6-DOF authority (aris_ctl.models.actuation checks rank 6):
# four horizontal coils at the sides push tangentially (coil1/coil2 along y at x = +-0.2 m,
# coil3/coil4 along x at y = +-0.2 m), so differential currents give Fx, Fy and common ones
# give the yaw moment Mz; four vertical coils at the corners give Fz, Mx and My. (The first
# layout pushed coil1/2 and coil3/4 radially, along lines through the centre: no Mz at all.)
actuators:
  - {name: coil1, location: [0.20, 0.0, 0.0], current_direction: [0, 0, 1], coil_length: 10 m, flux_density: [0.2, 0, 0]}
  - {name: coil2, location: [-0.20, 0.0, 0.0], current_direction: [0, 0, 1], coil_length: 10 m, flux_density: [-0.2, 0, 0]}
  - {name: coil3, location: [0.0, 0.20, 0.0], current_direction: [0, 0, 1], coil_length: 10 m, flux_density: [0, 0.2, 0]}
  - {name: coil4, location: [0.0, -0.20, 0.0], current_direction: [0, 0, 1], coil_length: 10 m, flux_density: [0, -0.2, 0]}
  - {name: coil5, location: [0.15, 0.15, 0.0], current_direction: [1, 0, 0], coil_length: 10 m, flux_density: [0, 0.2, 0]}
  - {name: coil6, location: [-0.15, 0.15, 0.0], current_direction: [1, 0, 0], coil_length: 10 m, flux_density: [0, 0.2, 0]}
  - {name: coil7, location: [-0.15, -0.15, 0.0], current_direction: [1, 0, 0], coil_length: 10 m, flux_density: [0, 0.2, 0]}
  - {name: coil8, location: [0.15, -0.15, 0.0], current_direction: [1, 0, 0], coil_length: 10 m, flux_density: [0, 0.2, 0]}

# The flotor's stops: +-1 cm from home along each stator axis at every flotor point the model
# knows (magnets, umbilical attachment, E, the sensed points). The nonlinear model ends there
# (simulate exits 1), as the ARIS model ends where its assembly chains lose their reach.
stops:
  gap: 1 cm                             # representative: the +-1 cm rattlespace of the MIM class

sensors:
  acceleration_point: [0.02, 0.01, 0.08]   # representative E: the sample location
  filter_corner: 100 Hz                     # omega_h (eq. 92), representative, >> 10 Hz band
  position_point: [0.0, 0.0, 0.0]           # representative: relative position sensed at the center

model:
  bias: shift

# Control design (aris_ctl/config/design.py; weights: aris_ctl/design/weights.py). Redesigned
# for flyable margins (the "Flyable designs" issue): every default margin requirement of check
# is met by h2 and mixed. What each weight is for, and what it replaced:
# * a_in at a realistic level (1e-4 m/s^2/sqrt(Hz)) beside honest sensor noise (1 ug/sqrt(Hz),
#   1 um/sqrt(Hz)): with a_in = 1 the noise never limited bandwidth (crossover 0.5-2.6 kHz,
#   sampled loop unstable).
# * acceleration weight only in the isolation band, from 0.005 Hz to 3 Hz (the old 0.001 Hz
#   corner put controller poles at -0.002 1/s and a near-cancelled centering loop: gain margin
#   0.03 dB). The 0.01 Hz corner of 2026-12-23 lagged the transmissibility at 0.01 Hz: the
#   environment's 3 sigma relative displacement of the mass centre, dominated by that band,
#   was 10.2 / 10.4 mm (y / z) against the 1 cm gap; at 0.005 Hz it is 9.35 / 9.54 mm and the
#   isolation margins at 0.01 Hz grow (x 1.38 -> 2.55 dB).
# * a_d / alpha_d shelf, large below 0.05 Hz: a low-frequency force disturbance punishes a
#   near-zero net centering stiffness (input PM 0.3 deg -> 84 deg); small above 0.05 Hz.
# * current weight 10 /A at DC, +20 dB/dec from 0.1 Hz, +40 dB/dec above 150 Hz, and the
#   implementation lag (1 ms delay + T/2 hold) in the design plant (implementation_delay): the
#   sampled 1 kHz loop keeps 7.3 dB / 46 deg disk margins at a ~17 Hz crossover. The earlier
#   zero at 1 Hz (+40 dB/dec from 60 Hz) crossed over at 32 Hz with 40 deg of continuous phase
#   margin, of which the 1.5 ms lag of the flight loop ate 23 deg (discrete disk 2.3 dB).
#   Below 0.1 Hz the weight stays at 10 /A: a lower corner (0.03-0.05 Hz) softens the
#   centering loop until the quasi-steady rattlespace fails. Passive isolation meets -60 dB at
#   10 Hz (-61 dB open loop on z), so the loop needs little gain there.
design:
  implementation_delay: true
  axes: [x, y, z]
  rotations: [x, y, z]
  performance:
    acceleration: {point: E, weight: {shape: bandpass, low: "0.005 Hz", high: "3 Hz", gain: 3.0e+4}}
    rattlespace:
      weight: {shape: constant, gain: 10.0}
      rotation_weight: {shape: constant, gain: 3.0}
    current: {weight: {shape: zpk, zeros: ["-0.1 Hz", "-150 Hz"], poles: ["-3000 Hz", "-3000 Hz"], gain: 6.0e+6}}
  disturbances:
    a_in: {weight: {shape: lowpass, corner: "100 Hz", gain: 1.0e-4}}
    a_d: {weight: {shape: shelf, corner: "0.05 Hz", dc_gain: 1.0, hf_gain: 1.0e-3, gain: 1.0e-2}}
    alpha_d: {weight: {shape: shelf, corner: "0.05 Hz", dc_gain: 1.0, hf_gain: 1.0e-3, gain: 1.0e-3}}
  measurements: [rel_pos, rel_rot, acc]
  noise:
    rel_pos: {shape: constant, gain: 1.0e-6}   # m/sqrt(Hz) (controller.position_noise_um_rthz)
    rel_rot: {shape: constant, gain: 1.0e-6}   # rad/sqrt(Hz)
    acc: {shape: constant, gain: 1.0e-5}       # m/s^2/sqrt(Hz) = 1 ug/sqrt(Hz)
  # Mixed H2/H-infinity: H2 = the whole plant (the h2 problem); H-infinity = the input-like
  # force disturbances -> weighted currents (close to the input complementary sensitivity, the
  # robust-stability channel of an input multiplicative uncertainty). On this plant (with the
  # implementation lag) the channel alone violates the Riccati assumptions (D21: a_d reaches
  # only the accelerometers), so no optimum is estimated for a default bound and the SGC LMIs
  # on the 62-state plant are ill conditioned (skipped); the bound is given: 0.79, 0.93 x the
  # h2 design's 0.8504, an active bound solved by the Youla path: H2 7.133057 against 7.133021,
  # channel 0.789946, controller of order 119 (balanced-truncated, verified), check passes (33
  # requirements; measured 2026-12-24 with the 0.005 Hz acceleration corner).
  mixed:
    gamma: 0.79     # representative: 0.93 x the h2 design's channel norm
    h2: {inputs: [], outputs: []}
    hinf: {inputs: [w.a_d, w.alpha_d], outputs: [z.u]}
  # Mixed sensitivity (MATLAB mixsyn): a relative-position centering loop only; it is not an
  # isolation design and synthesize says so (meets_requirements: false).
  mixsyn:
    inputs: [u]
    outputs: [y.rel_pos]
    at: output
    w1: {shape: lowpass, corner: "0.01 Hz", gain: 10.0}
    w2: {shape: constant, gain: 1.0e-3}
    w3: {shape: highpass, corner: "1 Hz", gain: 1.0}
  hinf: {tolerance: 1.0e-4}
  # LQG (Hampton et al. 1996): the frequency-shaped cost of Gupta (1980). A number is an
  # intensity, a weight spec a filter on that state group (the LQG problem is posed on the model
  # plus the filter states). Constant weights cannot isolate and stay robust at once: the
  # acceleration cost must live in the isolation band and the current cost must rise above the
  # crossover. The state-space translation of the h2 weights: x_c = the accelerometer-filtered
  # a_E (omega_h = 100 Hz, eq. 93), so its filter is the h2 acceleration band; x_a is the
  # flotor displacement at the umbilical point (intensity 100 = the rattlespace gain 10
  # squared); x_d = theta/2 (eq. 96), so 36 = (2 x 3)^2 is the rotation gain 3.
  lqg:
    state_weights:
      x_a: 100.0
      x_c: {shape: bandpass, low: "0.005 Hz", high: "3 Hz", gain: 3.0e+4}
      x_d: 36.0
    current_weight: {shape: zpk, zeros: ["-0.1 Hz", "-150 Hz"], poles: ["-3000 Hz", "-3000 Hz"], gain: 6.0e+6}
    process_noise:
      a_in: {shape: lowpass, corner: "100 Hz", gain: 1.0e-4}
      a_d: {shape: shelf, corner: "0.05 Hz", dc_gain: 1.0, hf_gain: 1.0e-3, gain: 1.0e-2}
      alpha_d: {shape: shelf, corner: "0.05 Hz", dc_gain: 1.0, hf_gain: 1.0e-3, gain: 1.0e-3}
    sensor_noise: {rel_pos: 1.0e-12, rel_rot: 1.0e-12, acc: 1.0e-10}  # (1 um, 1 urad, 1 ug)^2/Hz

# Time-response scenarios for `aris-ctl simulate` (kinds and amplitudes after the ARIS seed's
# section 7 tests, eqs. 60-61; scaled to the representative 20 kg MIM flotor).
simulation:
  scenarios:
    impulse_force:    {kind: impulse_force, amplitude: 2 N, decay: 100 1/s, axis: y, duration: 40 s, samples: 2001}
    impulse_moment:   {kind: impulse_moment, amplitude: 0.2 N*m, decay: 100 1/s, axis: z, duration: 40 s, samples: 2001}
    sine_force:       {kind: sine_force, amplitude: 0.05 N, frequency_ratio: 1.0, axis: x, duration: 60 s, samples: 3001}
    sine_moment:      {kind: sine_moment, amplitude: 0.002 N*m, frequency_ratio: 1.0, axis: y, duration: 60 s, samples: 3001}
    base_translation: {kind: base_translation, amplitude: 1 mm, frequency: 0.5 Hz, axis: y, duration: 40 s, samples: 4001}
    base_rotation:    {kind: base_rotation, amplitude: 0.001 rad, frequency: 0.5 Hz, axis: x, duration: 40 s, samples: 4001}
    # Judged by requirements.time_domain (closed loop, peaks against the budgets):
    crew_pushoff:       {kind: impulse_base, amplitude: "2.4e-3 m/s**2", decay: 10 1/s, axis: y, duration: 200 s, samples: 4001}  # rigid-body estimate: a 100 kg crew member pushing off at 1 m/s gives the 420 t ISS dv = 2.4e-4 m/s (momentum), here A/d over ~0.1 s; local structural amplification not included
    quasi_steady:       {kind: base_translation, amplitude: 0.248 m, frequency: 0.001 Hz, axis: x, start: steady, duration: 2000 s, samples: 2001}  # SSP 41000 quasi-steady level: 1 ug (= 0.248 m x (2 pi 0.001 Hz)^2) of stator acceleration, at 0.001 Hz (steady state)

# Requirements judged by `report` and `check` (aris_ctl/analysis/requirements.py). The isolation
# and ISS curves keep their sourced defaults (AIAA 2002-5020; SSP 41000 as PIMS draws it).
requirements:
  budgets:
    rattlespace: 1 cm        # representative: +-1 cm flotor gap of an experiment-level MIM
    current_limit: 2 A       # representative coil-amplifier limit (3-sigma current must stay below)
    sigma: 3
  time_domain:
    scenarios: [crew_pushoff, quasi_steady]   # closed-loop peaks vs rattlespace and current limit

# Implementation facts of the controller (aris_ctl/config/controller.py): check judges the
# delay margin against them (2 x delay + T/2) and samples the loop at this rate. Every value is
# representative: the MIM flight software rate and latency are not in the seeds.
controller:
  sample_rate: 1000 Hz                 # representative
  computational_delay: 1 ms            # representative: one sample of latency
  discretization: tustin               # representative
  amplifier_bandwidth: 1000 Hz         # representative: coil current loop
  accelerometer_noise_ug_rthz: 1.0     # representative: QA-class accelerometer floor
  position_noise_um_rthz: 1.0          # representative: relative-position sensor
  rotation_noise_urad_rthz: 2.0        # representative: from two position sensors
  force_constant_tolerance: 0.1        # representative: +-10 % (covered by the 6 dB margins)
  sources:
    all: representative (no flight values in the seeds)

# Uncertain parameters (aris_ctl/config/uncertainty.py): scale factors on this file's values,
# for `aris-ctl robustness` (mu analysis) and Monte Carlo. All representative: the ARIS seed
# calls the umbilicals "nonlinear, hysteretic, and poorly characterized" and gives no ranges;
# the force-constant range is controller.force_constant_tolerance (+-10 %).
uncertainty:
  source: representative
  umbilical_stiffness: {all: [0.5, 2.0]}     # representative: factor-2 stiffness knowledge
  umbilical_damping: {all: [0.5, 3.0]}       # representative: hysteretic, poorly known
  force_constant: {each: [0.9, 1.1]}         # representative: +-10 % per coil
  sensor_scale: {acc: [0.98, 1.02]}          # representative: +-2 % accelerometer scale
  unmodelled: {shape: highpass, corner: "200 Hz", gain: 1.0}   # representative: |W| = f/200 Hz
