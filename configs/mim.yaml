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

sensors:
  acceleration_point: [0.02, 0.01, 0.08]   # representative E: the sample location
  filter_corner: 100 Hz                     # omega_h (eq. 92), representative, >> 10 Hz band
  position_point: [0.0, 0.0, 0.0]           # representative: relative position sensed at the center

model:
  bias: shift

# Control design (owned by the synthesis work; see aris_ctl/config/design.py and the weight
# notes in aris_ctl/design/weights.py on implicit frequency weighting). Default method: h2.
# Acceleration weight 3e4 above 0.001 Hz makes the flotor inertially quiet from 0.01 Hz up;
# the rattlespace weights (position 10 /m, rotation 3 /rad) act like 10/s^2 on acceleration,
# so they take over only below ~0.003 Hz (the centering loop) and keep 3-sigma relative
# displacement < 1 cm in the representative ISS environment. The 100 Hz low-pass on the stator
# acceleration keeps w -> z strictly proper (finite H2 norm: a_in feeds a:E directly in ARIS).
design:
  axes: [x, y, z]
  rotations: [x, y, z]
  performance:
    acceleration: {point: E, weight: {shape: highpass, corner: "0.001 Hz", gain: 3.0e+4}}
    rattlespace:
      weight: {shape: constant, gain: 10.0}
      rotation_weight: {shape: constant, gain: 3.0}
    current: {weight: {shape: constant, gain: 0.01}}
  disturbances:
    a_in: {weight: {shape: lowpass, corner: "100 Hz", gain: 1.0}}
  measurements: [rel_pos, rel_rot, acc]
  noise:
    rel_pos: {shape: constant, gain: 1.0e-6}
    rel_rot: {shape: constant, gain: 1.0e-6}
    acc: {shape: constant, gain: 1.0e-6}
  # Mixed H2/H-infinity: both channels are the whole plant w -> z (empty lists = all), so the
  # H2 part is the h2 design problem and gamma caps the worst-case gain of the same weighted
  # outputs (dominated by the low-frequency rattlespace path a_in -> rel_pos). The H-infinity
  # optimum of that channel is 26505 and the h2 design reaches 44259; gamma = 1.5 x optimum
  # makes the bound active (a real trade-off: about 1 % more H2 cost, isolation still met).
  # gamma >= 44259 returns the h2 design itself; gamma < 26505 is infeasible (exit 3).
  mixed:
    h2: {inputs: [], outputs: []}
    hinf: {inputs: [], outputs: []}
    gamma: 4.0e+4
  # Mixed sensitivity (MATLAB mixsyn, `aris-ctl synthesize mixsyn`): a relative-position
  # centering loop from the coil currents to y.rel_pos, S/T at the plant output. W1 asks for
  # |S| < 0.1 below 0.01 Hz (the flotor held centered against quasi-static stator motion), W2
  # prices 1 A against 1 mm, W3 rolls T off above 1 Hz so the loop stays soft where isolation
  # matters. Reached gamma = 0.30 (< 1: every bound met). Rotations are left out: from the
  # currents to y.rel_rot at DC gamma cannot go below |W1(0)| (S(0) = 1 in some direction).
  # This is a centering loop, not an isolation design: it has no acceleration feedback, and
  # `aris-ctl check` with it reports a stable loop but fails the isolation requirement
  # (transmissibility +15 dB at 0.1 Hz); use h2/lqg/mixed for isolation.
  mixsyn:
    inputs: [u]
    outputs: [y.rel_pos]
    at: output
    w1: {shape: lowpass, corner: "0.01 Hz", gain: 10.0}
    w2: {shape: constant, gain: 1.0e-3}
    w3: {shape: highpass, corner: "1 Hz", gain: 1.0}
  hinf: {tolerance: 1.0e-4}
  lqg:
    state_weights: {x_a: 1.0, x_b: 0.0, x_c: 1.0e+7, x_d: 1.0, x_e: 0.0}
    current_weight: 1.0e-4
    process_noise: {a_in: 1.0}
    sensor_noise: {rel_pos: 1.0e-12, rel_rot: 1.0e-12, acc: 1.0e-12}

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
    crew_pushoff:       {kind: impulse_base, amplitude: "9.80665e-3 m/s**2", decay: 10 1/s, axis: y, duration: 200 s, samples: 4001}  # representative: a 1 mg station transient decaying in ~0.1 s, the order PIMS records for crew push-offs and exercise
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
