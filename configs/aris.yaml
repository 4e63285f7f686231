# Representative ARIS (Active Rack Isolation System) in an ISPR (International Standard Payload
# Rack), for control design. Sources, marked on every value:
#   TM                        the ARIS seed (Rupert, Hampton, Beech, NASA TM, Part Three)
#   public ISPR dimensions    ISPR envelope ~2.0 m tall, 1.05 m wide, 0.86 m deep
#   representative            chosen here: plausible, not measured (the TM's CAD geometry and
#                             umbilical data are not published; section 6)
# Stator frame S: origin at the center of the rack's bottom face (the z-panel side) with the rack
# at home; x across the width (left -> right), y through the depth (rear -> front, +y toward the
# aisle), z up the height. The flotor frame F is aligned with S at home.
name: aris-ispr-representative
system: aris
units: si
description: Representative ARIS rack (ISPR) with 8 actuator assemblies and 13 umbilicals.
sources:
  frame: public ISPR dimensions (origin at the center of the rack bottom; x width, y depth, z height)
  flotor.mass: representative (a loaded ISPR, ~700-1000 kg; the TM's section 7 uses 55.6 slug = 812 kg)
  flotor.inertia: representative (0.8 x a uniform 1.05 x 0.86 x 2.0 m box of 800 kg, small products)
  flotor.mass_center: representative (below mid-height, slightly rearward)
  umbilicals.count: TM (ARIS is nominally equipped with thirteen umbilicals, section 1)
  umbilicals.points: TM (attached to the ISS bottom plate and the base of the ISPR at the z-panel, section 1); coordinates representative within the public ISPR dimensions
  umbilicals.stiffness: representative (full 6x6 with coupling, eq. 36; the TM's verification value is 30 lbf/ft = 438 N/m)
  umbilicals.damping: representative (about 0.03 s x K, light structural damping)
  umbilicals.bias: representative (small preloads on three lines)
  actuators.layout: representative (eight assemblies in pairs at the rack's lower corners and sides, a vertical pushrod and a horizontal one per corner)
  actuators.geometry: representative (l1..l4, arm and pushrod mass properties; definitions per TM eqs. 17-20)
  actuators.flexure_stiffness: representative (soft cross-flexure, k1 = 0.05 N m/rad)
  actuators.force_constant: representative (voice coil, 2.2 N/A at A3)
  sensors: representative (E at a mid-rack experiment location; 100 Hz accelerometer filter corner)
  simulation: TM section 7 (kinds and amplitudes); axes, frequencies and durations representative

flotor:
  mass: 800 kg                       # representative (loaded ISPR)
  inertia: [[260.0, 3.0, -8.0],      # representative, kg m^2, about the mass center, S axes
            [3.0, 280.0, 5.0],
            [-8.0, 5.0, 100.0]]
  mass_center: [0.0, -0.05, 0.95]    # representative (m)

# Thirteen umbilicals (TM section 1) between the ISPR base (z-panel, z = 0) and the ISS bottom
# plate (z = -0.10). Frame: xi1 along the umbilical's horizontal run from the flotor to the
# stator point (yaw about z), xi3 = z.
# K, C: full 6x6 in the umbilical frame (order x1 x2 x3 phi1 phi2 phi3), units N/m, N/rad, N m/rad.
umbilicals:
  - name: power_main   # representative: main 120 Vdc power cable
    flotor_point: [-0.4, -0.38, 0.0]     # TM: base of the ISPR at the z-panel; coordinates representative (m)
    stator_point: [-0.4, -0.48, -0.1]   # TM: ISS bottom plate; coordinates representative (m)
    frame: {euler: [0 deg, 0 deg, -90.0 deg], sequence: XYZ}   # representative run direction
    stiffness: [[150, 18.4, -19.6, -1.98, -1.47, 2.09],
                [18.4, 90, -3.87, 2.14, -0.452, -0.697],
                [-19.6, -3.87, 210, -2.15, 5.07, 4.46],
                [-1.98, 2.14, -2.15, 3, -0.285, 0.361],
                [-1.47, -0.452, 5.07, -0.285, 2.4, -0.257],
                [2.09, -0.697, 4.46, 0.361, -0.257, 3.6]]   # representative
    damping: [[4.95, 0.56, -0.578, -0.0576, -0.0444, 0.0608],
                [0.56, 2.97, -0.118, 0.0641, -0.0156, -0.0202],
                [-0.578, -0.118, 6.93, -0.0632, 0.153, 0.134],
                [-0.0576, 0.0641, -0.0632, 0.099, -0.00875, 0.0111],
                [-0.0444, -0.0156, 0.153, -0.00875, 0.0792, -0.00787],
                [0.0608, -0.0202, 0.134, 0.0111, -0.00787, 0.119]]   # representative (N s/m, N s/rad, N m s/rad)
    bias_force: [0.0, 0.3, 0.0]     # representative preload (N, umbilical frame)
    bias_moment: [0.0, 0.0, 0.0]   # representative (N m, umbilical frame)
  - name: power_aux   # representative: auxiliary power cable
    flotor_point: [-0.32, -0.38, 0.0]     # TM: base of the ISPR at the z-panel; coordinates representative (m)
    stator_point: [-0.32, -0.48, -0.1]   # TM: ISS bottom plate; coordinates representative (m)
    frame: {euler: [0 deg, 0 deg, -90.0 deg], sequence: XYZ}   # representative run direction
    stiffness: [[80, 9.44, 0.792, -2.07, 2.07, -1.74],
                [9.44, 48, -7.57, -0.782, -0.0977, -1.57],
                [0.792, -7.57, 112, -0.973, -0.601, 1.35],
                [-2.07, -0.782, -0.973, 1.5, -0.0291, 0.183],
                [2.07, -0.0977, -0.601, -0.0291, 1.2, 0.248],
                [-1.74, -1.57, 1.35, 0.183, 0.248, 1.8]]   # representative
    damping: [[2.64, 0.276, 0.0247, -0.0636, 0.0627, -0.0507],
                [0.276, 1.58, -0.226, -0.0223, -0.00367, -0.0496],
                [0.0247, -0.226, 3.7, -0.03, -0.0213, 0.0427],
                [-0.0636, -0.0223, -0.03, 0.0495, -0.000701, 0.00533],
                [0.0627, -0.00367, -0.0213, -0.000701, 0.0396, 0.00738],
                [-0.0507, -0.0496, 0.0427, 0.00533, 0.00738, 0.0594]]   # representative (N s/m, N s/rad, N m s/rad)
  - name: data_1553   # representative: MIL-STD-1553 data cable
    flotor_point: [-0.24, -0.38, 0.0]     # TM: base of the ISPR at the z-panel; coordinates representative (m)
    stator_point: [-0.24, -0.48, -0.1]   # TM: ISS bottom plate; coordinates representative (m)
    frame: {euler: [0 deg, 0 deg, -90.0 deg], sequence: XYZ}   # representative run direction
    stiffness: [[20, -3.19, -1.66, 0.0798, 0.356, 0.235],
                [-3.19, 12, -0.651, -0.28, -0.0634, -0.12],
                [-1.66, -0.651, 28, -0.348, 0.149, 0.519],
                [0.0798, -0.28, -0.348, 0.3, 0.00361, -0.00845],
                [0.356, -0.0634, 0.149, 0.00361, 0.24, -0.000513],
                [0.235, -0.12, 0.519, -0.00845, -0.000513, 0.36]]   # representative
    damping: [[0.66, -0.0974, -0.0542, 0.00258, 0.0105, 0.00725],
                [-0.0974, 0.396, -0.0186, -0.00836, -0.00225, -0.00339],
                [-0.0542, -0.0186, 0.924, -0.0107, 0.00456, 0.0162],
                [0.00258, -0.00836, -0.0107, 0.0099, 0.000123, -0.000313],
                [0.0105, -0.00225, 0.00456, 0.000123, 0.00792, -9.9e-06],
                [0.00725, -0.00339, 0.0162, -0.000313, -9.9e-06, 0.0119]]   # representative (N s/m, N s/rad, N m s/rad)
  - name: ethernet   # representative: Ethernet (medium-rate data) cable
    flotor_point: [-0.16, -0.38, 0.0]     # TM: base of the ISPR at the z-panel; coordinates representative (m)
    stator_point: [-0.16, -0.48, -0.1]   # TM: ISS bottom plate; coordinates representative (m)
    frame: {euler: [0 deg, 0 deg, -90.0 deg], sequence: XYZ}   # representative run direction
    stiffness: [[15, 2.43, -0.514, -0.0302, 0.155, 0.134],
                [2.43, 9, -0.162, 0.105, -0.0116, 0.165],
                [-0.514, -0.162, 21, -0.208, -0.125, -0.249],
                [-0.0302, 0.105, -0.208, 0.2, 0.0175, -0.0172],
                [0.155, -0.0116, -0.125, 0.0175, 0.16, 0.00136],
                [0.134, 0.165, -0.249, -0.0172, 0.00136, 0.24]]   # representative
    damping: [[0.495, 0.0731, -0.0127, -0.00054, 0.00491, 0.00356],
                [0.0731, 0.297, -0.00436, 0.00322, -0.000341, 0.00526],
                [-0.0127, -0.00436, 0.693, -0.00598, -0.0035, -0.00773],
                [-0.00054, 0.00322, -0.00598, 0.0066, 0.00057, -0.000517],
                [0.00491, -0.000341, -0.0035, 0.00057, 0.00528, 3.47e-05],
                [0.00356, 0.00526, -0.00773, -0.000517, 3.47e-05, 0.00792]]   # representative (N s/m, N s/rad, N m s/rad)
  - name: video_fiber   # representative: fiber-optic video/high-rate data
    flotor_point: [-0.08, -0.38, 0.0]     # TM: base of the ISPR at the z-panel; coordinates representative (m)
    stator_point: [-0.08, -0.48, -0.1]   # TM: ISS bottom plate; coordinates representative (m)
    frame: {euler: [0 deg, 0 deg, -90.0 deg], sequence: XYZ}   # representative run direction
    stiffness: [[10, 0.998, 0.862, 0.192, -0.0824, -0.0446],
                [0.998, 6, 0.12, -0.086, -0.0115, 0.154],
                [0.862, 0.12, 14, -0.074, 0.0944, 0.163],
                [0.192, -0.086, -0.074, 0.1, 0.00769, -0.000793],
                [-0.0824, -0.0115, 0.0944, 0.00769, 0.08, 0.00903],
                [-0.0446, 0.154, 0.163, -0.000793, 0.00903, 0.12]]   # representative
    damping: [[0.33, 0.0316, 0.0282, 0.0056, -0.00243, -0.00126],
                [0.0316, 0.198, 0.00341, -0.00249, -0.000211, 0.0045],
                [0.0282, 0.00341, 0.462, -0.0024, 0.00295, 0.005],
                [0.0056, -0.00249, -0.0024, 0.0033, 0.000205, -2.65e-05],
                [-0.00243, -0.000211, 0.00295, 0.000205, 0.00264, 0.000265],
                [-0.00126, 0.0045, 0.005, -2.65e-05, 0.000265, 0.00396]]   # representative (N s/m, N s/rad, N m s/rad)
  - name: water_mt_supply   # representative: moderate-temperature cooling water, supply hose
    flotor_point: [0.05, -0.36, 0.0]     # TM: base of the ISPR at the z-panel; coordinates representative (m)
    stator_point: [0.05, -0.48, -0.1]   # TM: ISS bottom plate; coordinates representative (m)
    frame: {euler: [0 deg, 0 deg, -90.0 deg], sequence: XYZ}   # representative run direction
    stiffness: [[250, -7.78, 9.75, -7.76, 2.74, -0.805],
                [-7.78, 150, 32.5, 3.33, 0.175, -3.99],
                [9.75, 32.5, 350, 0.0847, -7.54, -8.14],
                [-7.76, 3.33, 0.0847, 5, -0.088, 0.561],
                [2.74, 0.175, -7.54, -0.088, 4, -0.304],
                [-0.805, -3.99, -8.14, 0.561, -0.304, 6]]   # representative
    damping: [[8.25, -0.284, 0.304, -0.231, 0.0821, -0.0323],
                [-0.284, 4.95, 1.01, 0.103, 0.00966, -0.122],
                [0.304, 1.01, 11.6, 0.00497, -0.236, -0.24],
                [-0.231, 0.103, 0.00497, 0.165, -0.00357, 0.0153],
                [0.0821, 0.00966, -0.236, -0.00357, 0.132, -0.00841],
                [-0.0323, -0.122, -0.24, 0.0153, -0.00841, 0.198]]   # representative (N s/m, N s/rad, N m s/rad)
    bias_force: [0.0, 0.0, -0.8]     # representative preload (N, umbilical frame)
    bias_moment: [0.0, 0.02, 0.0]   # representative (N m, umbilical frame)
  - name: water_mt_return   # representative: moderate-temperature cooling water, return hose
    flotor_point: [0.13, -0.36, 0.0]     # TM: base of the ISPR at the z-panel; coordinates representative (m)
    stator_point: [0.13, -0.48, -0.1]   # TM: ISS bottom plate; coordinates representative (m)
    frame: {euler: [0 deg, 0 deg, -90.0 deg], sequence: XYZ}   # representative run direction
    stiffness: [[250, -6.54, 15.1, 0.867, 0.961, -0.496],
                [-6.54, 150, 10.2, 1.74, -2.04, 2.4],
                [15.1, 10.2, 350, 0.34, -5.35, -1.63],
                [0.867, 1.74, 0.34, 5, -0.294, 0.0719],
                [0.961, -2.04, -5.35, -0.294, 4, -0.567],
                [-0.496, 2.4, -1.63, 0.0719, -0.567, 6]]   # representative
    damping: [[8.25, -0.17, 0.446, 0.0287, 0.0319, -0.0189],
                [-0.17, 4.95, 0.363, 0.0536, -0.066, 0.0673],
                [0.446, 0.363, 11.6, 0.0108, -0.159, -0.0461],
                [0.0287, 0.0536, 0.0108, 0.165, -0.0087, 0.00211],
                [0.0319, -0.066, -0.159, -0.0087, 0.132, -0.0172],
                [-0.0189, 0.0673, -0.0461, 0.00211, -0.0172, 0.198]]   # representative (N s/m, N s/rad, N m s/rad)
  - name: water_lt_supply   # representative: low-temperature cooling water, supply hose
    flotor_point: [0.21, -0.36, 0.0]     # TM: base of the ISPR at the z-panel; coordinates representative (m)
    stator_point: [0.21, -0.48, -0.1]   # TM: ISS bottom plate; coordinates representative (m)
    frame: {euler: [0 deg, 0 deg, -90.0 deg], sequence: XYZ}   # representative run direction
    stiffness: [[200, 21, 19.4, 3.52, 1.01, -1.22],
                [21, 120, -4.84, -3.26, 1.75, -0.533],
                [19.4, -4.84, 280, 2.15, 3.04, -0.35],
                [3.52, -3.26, 2.15, 4, -0.15, -0.182],
                [1.01, 1.75, 3.04, -0.15, 3.2, 0.627],
                [-1.22, -0.533, -0.35, -0.182, 0.627, 4.8]]   # representative
    damping: [[6.6, 0.616, 0.6, 0.11, 0.0291, -0.029],
                [0.616, 3.96, -0.169, -0.0931, 0.0536, -0.0172],
                [0.6, -0.169, 9.24, 0.0626, 0.0918, -0.0114],
                [0.11, -0.0931, 0.0626, 0.132, -0.00449, -0.00454],
                [0.0291, 0.0536, 0.0918, -0.00449, 0.106, 0.0187],
                [-0.029, -0.0172, -0.0114, -0.00454, 0.0187, 0.158]]   # representative (N s/m, N s/rad, N m s/rad)
  - name: water_lt_return   # representative: low-temperature cooling water, return hose
    flotor_point: [0.29, -0.36, 0.0]     # TM: base of the ISPR at the z-panel; coordinates representative (m)
    stator_point: [0.29, -0.48, -0.1]   # TM: ISS bottom plate; coordinates representative (m)
    frame: {euler: [0 deg, 0 deg, -90.0 deg], sequence: XYZ}   # representative run direction
    stiffness: [[200, -35.2, -26.9, -5.62, -0.763, -1.51],
                [-35.2, 120, 18.9, -0.00855, 1.69, 1.22],
                [-26.9, 18.9, 280, 2.66, -2.01, -3.62],
                [-5.62, -0.00855, 2.66, 4, 0.0975, 0.746],
                [-0.763, 1.69, -2.01, 0.0975, 3.2, -0.275],
                [-1.51, 1.22, -3.62, 0.746, -0.275, 4.8]]   # representative
    damping: [[6.6, -1.08, -0.822, -0.164, -0.0237, -0.0486],
                [-1.08, 3.96, 0.564, -0.00542, 0.0561, 0.0328],
                [-0.822, 0.564, 9.24, 0.0783, -0.0627, -0.112],
                [-0.164, -0.00542, 0.0783, 0.132, 0.00263, 0.022],
                [-0.0237, 0.0561, -0.0627, 0.00263, 0.106, -0.0084],
                [-0.0486, 0.0328, -0.112, 0.022, -0.0084, 0.158]]   # representative (N s/m, N s/rad, N m s/rad)
  - name: vacuum_exhaust   # representative: vacuum exhaust line (stiff, large bore)
    flotor_point: [0.38, -0.3, 0.0]     # TM: base of the ISPR at the z-panel; coordinates representative (m)
    stator_point: [0.45, -0.45, -0.1]   # TM: ISS bottom plate; coordinates representative (m)
    frame: {euler: [0 deg, 0 deg, -65.0 deg], sequence: XYZ}   # representative run direction
    stiffness: [[300, -22.5, -36.7, 3.36, -1.88, 8.63],
                [-22.5, 180, -55.8, -2.72, -0.248, -4.9],
                [-36.7, -55.8, 420, -4.31, 0.531, -6.03],
                [3.36, -2.72, -4.31, 6, 0.234, 0.869],
                [-1.88, -0.248, 0.531, 0.234, 4.8, 0.575],
                [8.63, -4.9, -6.03, 0.869, 0.575, 7.2]]   # representative
    damping: [[9.9, -0.642, -1.06, 0.104, -0.0622, 0.26],
                [-0.642, 5.94, -1.69, -0.0829, -0.0053, -0.148],
                [-1.06, -1.69, 13.9, -0.132, 0.0177, -0.182],
                [0.104, -0.0829, -0.132, 0.198, 0.00788, 0.0251],
                [-0.0622, -0.0053, 0.0177, 0.00788, 0.158, 0.0169],
                [0.26, -0.148, -0.182, 0.0251, 0.0169, 0.238]]   # representative (N s/m, N s/rad, N m s/rad)
    bias_force: [0.5, 0.0, 0.0]     # representative preload (N, umbilical frame)
    bias_moment: [0.0, 0.0, 0.01]   # representative (N m, umbilical frame)
  - name: waste_gas   # representative: waste gas line
    flotor_point: [0.38, -0.2, 0.0]     # TM: base of the ISPR at the z-panel; coordinates representative (m)
    stator_point: [0.45, -0.3, -0.1]   # TM: ISS bottom plate; coordinates representative (m)
    frame: {euler: [0 deg, 0 deg, -55.0 deg], sequence: XYZ}   # representative run direction
    stiffness: [[120, -5.61, 32.3, 0.289, -1.4, -0.779],
                [-5.61, 72, 22.3, 1.35, -0.877, -1.53],
                [32.3, 22.3, 168, 1.69, 0.125, 0.312],
                [0.289, 1.35, 1.69, 2, 0.00469, -0.367],
                [-1.4, -0.877, 0.125, 0.00469, 1.6, -0.421],
                [-0.779, -1.53, 0.312, -0.367, -0.421, 2.4]]   # representative
    damping: [[3.96, -0.157, 0.966, 0.00714, -0.0392, -0.0259],
                [-0.157, 2.38, 0.666, 0.0434, -0.0288, -0.0452],
                [0.966, 0.666, 5.54, 0.0547, -3e-05, 0.0136],
                [0.00714, 0.0434, 0.0547, 0.066, -0.000246, -0.0109],
                [-0.0392, -0.0288, -3e-05, -0.000246, 0.0528, -0.0127],
                [-0.0259, -0.0452, 0.0136, -0.0109, -0.0127, 0.0792]]   # representative (N s/m, N s/rad, N m s/rad)
  - name: nitrogen   # representative: gaseous nitrogen line
    flotor_point: [0.38, -0.1, 0.0]     # TM: base of the ISPR at the z-panel; coordinates representative (m)
    stator_point: [0.45, -0.15, -0.1]   # TM: ISS bottom plate; coordinates representative (m)
    frame: {euler: [0 deg, 0 deg, -35.5 deg], sequence: XYZ}   # representative run direction
    stiffness: [[60, 5.93, 3.84, 0.554, -0.937, 0.0423],
                [5.93, 36, 3.9, -0.0684, 0.241, -0.154],
                [3.84, 3.9, 84, -1.03, -0.645, -0.0508],
                [0.554, -0.0684, -1.03, 1, -0.165, 0.198],
                [-0.937, 0.241, -0.645, -0.165, 0.8, -0.103],
                [0.0423, -0.154, -0.0508, 0.198, -0.103, 1.2]]   # representative
    damping: [[1.98, 0.169, 0.112, 0.0166, -0.0283, 0.00342],
                [0.169, 1.19, 0.116, -0.00204, 0.00725, -0.00546],
                [0.112, 0.116, 2.77, -0.0284, -0.0198, -0.00184],
                [0.0166, -0.00204, -0.0284, 0.033, -0.00494, 0.00586],
                [-0.0283, 0.00725, -0.0198, -0.00494, 0.0264, -0.00289],
                [0.00342, -0.00546, -0.00184, 0.00586, -0.00289, 0.0396]]   # representative (N s/m, N s/rad, N m s/rad)
  - name: aris_power   # representative: ARIS electronics power and data cable
    flotor_point: [-0.38, -0.2, 0.0]     # TM: base of the ISPR at the z-panel; coordinates representative (m)
    stator_point: [-0.45, -0.3, -0.1]   # TM: ISS bottom plate; coordinates representative (m)
    frame: {euler: [0 deg, 0 deg, -125.0 deg], sequence: XYZ}   # representative run direction
    stiffness: [[40, 1.84, 4.16, 0.383, -0.0329, -0.348],
                [1.84, 24, 8.48, 0.214, -0.126, -0.249],
                [4.16, 8.48, 56, 0.0489, 0.275, 0.281],
                [0.383, 0.214, 0.0489, 0.5, 0.027, -0.00448],
                [-0.0329, -0.126, 0.275, 0.027, 0.4, -0.0147],
                [-0.348, -0.249, 0.281, -0.00448, -0.0147, 0.6]]   # representative
    damping: [[1.32, 0.0523, 0.122, 0.0114, -0.000724, -0.00955],
                [0.0523, 0.792, 0.265, 0.00672, -0.00334, -0.00805],
                [0.122, 0.265, 1.85, 0.00164, 0.0094, 0.00788],
                [0.0114, 0.00672, 0.00164, 0.0165, 0.000747, -0.000118],
                [-0.000724, -0.00334, 0.0094, 0.000747, 0.0132, -0.000382],
                [-0.00955, -0.00805, 0.00788, -0.000118, -0.000382, 0.0198]]   # representative (N s/m, N s/rad, N m s/rad)

# Eight actuator assemblies (TM sections 2-4): cross-flexure F_i and frame f^i (rows f1 f2 f3 in
# S components; f2 along the pushrod toward the arm, f1 along the arm's other segment toward
# the upper stinger, f3 = f1 x f2 the flexure axis), arm lengths l1, l2 (eq. 17), pushrod length
# l3 (eq. 18), coil offset l4 (eq. 14), arm and pushrod mass properties (eqs. 19-20).
actuators:
  - name: coil1   # representative: left-rear corner, vertical pushrod (f2 = +z)
    cross_flexure: {point: [-0.45, -0.35, 0.25], frame: [[1, 0, 0], [0, 0, 1], [0, -1, 0]]}   # representative (m)
    l1: 0.05 m   # representative
    l2: 0.04 m   # representative (lever arm of the pushrod about the flexure)
    l3: 0.2 m   # representative (pushrod length)
    l4: 0.06 m   # representative (coil beyond the elbow)
    arm: {mass: 0.30 kg, principal: [2.0e-4, 1.0e-4, 2.5e-4], a1: -0.02 m, a2: 0.01 m}   # representative (kg m^2)
    pushrod: {mass: 0.10 kg, principal: [3.3e-4, 1.0e-6, 3.3e-4], p2: 0.10 m}   # representative (kg m^2)
    flexure_stiffness: 0.05 N*m/rad   # representative
    force_constant: 2.2 N/A           # representative
    coil_reaction: arm                # TM eqs. 13-15: the coil sits on the arm at A3
  - name: coil2   # representative: left-rear corner, horizontal pushrod to the rear (f2 = +y)
    cross_flexure: {point: [-0.45, -0.35, 0.1], frame: [[0, 0, 1], [0, 1, 0], [-1, 0, 0]]}   # representative (m)
    l1: 0.05 m   # representative
    l2: 0.04 m   # representative (lever arm of the pushrod about the flexure)
    l3: 0.2 m   # representative (pushrod length)
    l4: 0.06 m   # representative (coil beyond the elbow)
    arm: {mass: 0.30 kg, principal: [2.0e-4, 1.0e-4, 2.5e-4], a1: -0.02 m, a2: 0.01 m}   # representative (kg m^2)
    pushrod: {mass: 0.10 kg, principal: [3.3e-4, 1.0e-6, 3.3e-4], p2: 0.10 m}   # representative (kg m^2)
    flexure_stiffness: 0.05 N*m/rad   # representative
    force_constant: 2.2 N/A           # representative
    coil_reaction: arm                # TM eqs. 13-15: the coil sits on the arm at A3
  - name: coil3   # representative: right-rear corner, vertical pushrod (f2 = +z)
    cross_flexure: {point: [0.45, -0.35, 0.25], frame: [[-1, 0, 0], [0, 0, 1], [0, 1, 0]]}   # representative (m)
    l1: 0.05 m   # representative
    l2: 0.04 m   # representative (lever arm of the pushrod about the flexure)
    l3: 0.2 m   # representative (pushrod length)
    l4: 0.06 m   # representative (coil beyond the elbow)
    arm: {mass: 0.30 kg, principal: [2.0e-4, 1.0e-4, 2.5e-4], a1: -0.02 m, a2: 0.01 m}   # representative (kg m^2)
    pushrod: {mass: 0.10 kg, principal: [3.3e-4, 1.0e-6, 3.3e-4], p2: 0.10 m}   # representative (kg m^2)
    flexure_stiffness: 0.05 N*m/rad   # representative
    force_constant: 2.2 N/A           # representative
    coil_reaction: arm                # TM eqs. 13-15: the coil sits on the arm at A3
  - name: coil4   # representative: right-rear corner, horizontal pushrod to the rear (f2 = +y)
    cross_flexure: {point: [0.45, -0.35, 0.1], frame: [[0, 0, 1], [0, 1, 0], [-1, 0, 0]]}   # representative (m)
    l1: 0.05 m   # representative
    l2: 0.04 m   # representative (lever arm of the pushrod about the flexure)
    l3: 0.2 m   # representative (pushrod length)
    l4: 0.06 m   # representative (coil beyond the elbow)
    arm: {mass: 0.30 kg, principal: [2.0e-4, 1.0e-4, 2.5e-4], a1: -0.02 m, a2: 0.01 m}   # representative (kg m^2)
    pushrod: {mass: 0.10 kg, principal: [3.3e-4, 1.0e-6, 3.3e-4], p2: 0.10 m}   # representative (kg m^2)
    flexure_stiffness: 0.05 N*m/rad   # representative
    force_constant: 2.2 N/A           # representative
    coil_reaction: arm                # TM eqs. 13-15: the coil sits on the arm at A3
  - name: coil5   # representative: left-front corner, vertical pushrod (f2 = +z)
    cross_flexure: {point: [-0.45, 0.3, 0.25], frame: [[1, 0, 0], [0, 0, 1], [0, -1, 0]]}   # representative (m)
    l1: 0.05 m   # representative
    l2: 0.04 m   # representative (lever arm of the pushrod about the flexure)
    l3: 0.2 m   # representative (pushrod length)
    l4: 0.06 m   # representative (coil beyond the elbow)
    arm: {mass: 0.30 kg, principal: [2.0e-4, 1.0e-4, 2.5e-4], a1: -0.02 m, a2: 0.01 m}   # representative (kg m^2)
    pushrod: {mass: 0.10 kg, principal: [3.3e-4, 1.0e-6, 3.3e-4], p2: 0.10 m}   # representative (kg m^2)
    flexure_stiffness: 0.05 N*m/rad   # representative
    force_constant: 2.2 N/A           # representative
    coil_reaction: arm                # TM eqs. 13-15: the coil sits on the arm at A3
  - name: coil6   # representative: left side, front, horizontal pushrod across (f2 = +x)
    cross_flexure: {point: [-0.45, 0.3, 0.1], frame: [[0, 0, 1], [1, 0, 0], [0, 1, 0]]}   # representative (m)
    l1: 0.05 m   # representative
    l2: 0.04 m   # representative (lever arm of the pushrod about the flexure)
    l3: 0.2 m   # representative (pushrod length)
    l4: 0.06 m   # representative (coil beyond the elbow)
    arm: {mass: 0.30 kg, principal: [2.0e-4, 1.0e-4, 2.5e-4], a1: -0.02 m, a2: 0.01 m}   # representative (kg m^2)
    pushrod: {mass: 0.10 kg, principal: [3.3e-4, 1.0e-6, 3.3e-4], p2: 0.10 m}   # representative (kg m^2)
    flexure_stiffness: 0.05 N*m/rad   # representative
    force_constant: 2.2 N/A           # representative
    coil_reaction: arm                # TM eqs. 13-15: the coil sits on the arm at A3
  - name: coil7   # representative: right-front corner, vertical pushrod (f2 = +z)
    cross_flexure: {point: [0.45, 0.3, 0.25], frame: [[-1, 0, 0], [0, 0, 1], [0, 1, 0]]}   # representative (m)
    l1: 0.05 m   # representative
    l2: 0.04 m   # representative (lever arm of the pushrod about the flexure)
    l3: 0.2 m   # representative (pushrod length)
    l4: 0.06 m   # representative (coil beyond the elbow)
    arm: {mass: 0.30 kg, principal: [2.0e-4, 1.0e-4, 2.5e-4], a1: -0.02 m, a2: 0.01 m}   # representative (kg m^2)
    pushrod: {mass: 0.10 kg, principal: [3.3e-4, 1.0e-6, 3.3e-4], p2: 0.10 m}   # representative (kg m^2)
    flexure_stiffness: 0.05 N*m/rad   # representative
    force_constant: 2.2 N/A           # representative
    coil_reaction: arm                # TM eqs. 13-15: the coil sits on the arm at A3
  - name: coil8   # representative: right side, front, horizontal pushrod across (f2 = -x)
    cross_flexure: {point: [0.45, 0.3, 0.1], frame: [[0, 0, 1], [-1, 0, 0], [0, -1, 0]]}   # representative (m)
    l1: 0.05 m   # representative
    l2: 0.04 m   # representative (lever arm of the pushrod about the flexure)
    l3: 0.2 m   # representative (pushrod length)
    l4: 0.06 m   # representative (coil beyond the elbow)
    arm: {mass: 0.30 kg, principal: [2.0e-4, 1.0e-4, 2.5e-4], a1: -0.02 m, a2: 0.01 m}   # representative (kg m^2)
    pushrod: {mass: 0.10 kg, principal: [3.3e-4, 1.0e-6, 3.3e-4], p2: 0.10 m}   # representative (kg m^2)
    flexure_stiffness: 0.05 N*m/rad   # representative
    force_constant: 2.2 N/A           # representative
    coil_reaction: arm                # TM eqs. 13-15: the coil sits on the arm at A3

sensors:
  acceleration_point: [0.10, 0.15, 1.20]   # representative: an experiment in a mid-rack drawer (m)
  filter_corner: 100 Hz                    # representative (omega_h, MIM seed eq. 92)
  position_point: [0.0, 0.0, 0.0]          # representative: center of the rack bottom
  points:
    rack_top: [0.0, 0.0, 2.0]              # public ISPR dimensions (top center)

model:
  bias: shift                              # representative choice
  actuator_stiffness_scale: 1.0

# Named test inputs for `simulate` (aris_ctl/scenarios.py). Kinds and amplitudes: TM section 7
# (eqs. 60-61, 3 lbf, 0.09 lbf ft, 0.25 in, 0.001 rad); axes, ratios, durations: representative.
simulation:
  scenarios:
    impulse_force:      {kind: impulse_force, amplitude: 100 lbf, decay: 100 1/s, axis: y, duration: 60 s, samples: 3001}      # TM eq. 60
    impulse_moment:     {kind: impulse_moment, amplitude: 100 lbf*ft, decay: 100 1/s, axis: y, duration: 60 s, samples: 3001}  # TM eq. 61
    sine_force:         {kind: sine_force, amplitude: 3 lbf, frequency_ratio: 1.0, axis: y, duration: 120 s, samples: 3001}      # TM 7.2
    sine_moment:        {kind: sine_moment, amplitude: 0.09 lbf*ft, frequency_ratio: 1.0, axis: y, duration: 120 s, samples: 3001}  # TM 7.4
    base_translation:   {kind: base_translation, amplitude: 0.25 in, frequency: 1 Hz, axis: y, duration: 60 s, samples: 6001}   # TM 7.5 amplitude
    base_rotation:      {kind: base_rotation, amplitude: 0.001 rad, frequency: 0.5 Hz, axis: y, duration: 60 s, samples: 6001}  # TM 7.6 amplitude
    # Judged by requirements.time_domain (closed loop, peaks against the budgets):
    crew_pushoff:       {kind: impulse_base, amplitude: "2.4e-3 m/s**2", decay: 10 1/s, axis: y, duration: 200 s, samples: 4001}  # rigid-body estimate: a 100 kg crew member pushing off at 1 m/s gives the 420 t ISS dv = 2.4e-4 m/s (momentum), here A/d over ~0.1 s; local structural amplification not included
    coil_drive:         {kind: sine_current, amplitude: 0.05 A, frequency: 0.2 Hz, coils: {coil1: 1.0, coil3: 1.0, coil5: 1.0, coil7: 1.0}, axis: z, duration: 30 s, samples: 601}  # representative: the four vertical coils together, open loop (the current -> motion channel, nonlinear vs linear)
    quasi_steady:       {kind: base_translation, amplitude: 0.248 m, frequency: 0.001 Hz, axis: x, start: steady, duration: 2000 s, samples: 2001}  # SSP 41000 quasi-steady level: 1 ug (= 0.248 m x (2 pi 0.001 Hz)^2) of stator acceleration, at 0.001 Hz (steady state)

# Control design (aris_ctl/config/design.py; weights: aris_ctl/design/weights.py), redesigned
# for flyable margins (the "Flyable designs" issue): h2 and mixed meet every default
# requirement of check. The recipe is configs/mim.yaml's, scaled to the 40x heavier rack:
# * a_in at a realistic level (1e-4 m/s^2/sqrt(Hz)) beside honest sensor noise (1 ug/sqrt(Hz),
#   1 um/sqrt(Hz)): with a_in = 1 noise never limited bandwidth (crossover above 1 kHz).
# * acceleration weight only in the isolation band, from 0.005 Hz to 3 Hz (the old 0.001 Hz
#   corner gave a near-cancelled centering loop: gain margin 0.03 dB, delay margin 1 us; the
#   0.01 Hz corner of 2026-12-23 lagged the transmissibility at 0.01 Hz, and the environment's
#   3 sigma relative displacement, dominated by that band, was larger).
# * a_d / alpha_d shelf, large below 0.05 Hz: punishes a near-zero net centering stiffness; the
#   torque shelf at 1e-2 also removes a rotational-loop disk-margin limit at 0.89 Hz.
# Redesigned for the flight loop (the export issue): the sampled 1 kHz loop with 1 ms latency
# keeps 7.2 dB / 43 deg of simultaneous input disk margin (was 1.5 dB / 10 deg: the 1.5 ms lag
# ate 30 deg at the 40 Hz crossover), found with `aris-ctl sweep --checks flight`:
# * the implementation lag (1 ms delay + T/2 hold) in the design plant (implementation_delay);
# * current weight 0.14 /A at DC, +20 dB/dec from 0.3 Hz, flat from 60 Hz to 400 Hz, then
#   rising again; |W(10 Hz)| = 4.7 /A as before. The old +40 dB/dec from 80 Hz made the loop
#   fall at -29 dB/dec from 10 to 40 Hz (phase -135 deg before the lag); flat, the loop falls
#   near -20 dB/dec through the crossover, where the lag costs least. Passive z is only -49 dB
#   at 10 Hz (assembly mass floor above 5 Hz), so the loop needs ~11 dB of gain there;
# * a disturbance on every coil above 15 Hz (disturbances.input, 2e-3 A/sqrt(Hz), second-order
#   high-pass): loop-transfer recovery at the plant input, where the disk margin is judged
#   (+1 dB of disk margin; a constant one spoils the 0.005 Hz centering loop).
design:
  implementation_delay: true
  axes: [x, y, z]
  rotations: [x, y, z]
  performance:
    acceleration: {point: E, weight: {shape: bandpass, low: "0.005 Hz", high: "3 Hz", gain: 3.0e+4}}
    rattlespace:
      weight: {shape: constant, gain: 7.5}
      rotation_weight: {shape: constant, gain: 5.0}
      # Flotor points (z.point_pos.<point>.<axis>), the rack held inside its 12.7 mm gap:
      # * the mass centre in x and y, constant: the rack pivoted about its bottom (where
      #   y.rel_pos is measured) under the 1 ug quasi-steady load, 19.6 mrad, its top 44.5 mm
      #   out; z carries no quasi-steady load and keeps its isolation margin;
      # * the rack top in x and y, in the band 0.0015-0.028 Hz: the 3 sigma budget of the
      #   environment lives in its lowest one-third-octave band (0.009-0.016 Hz holds 80 %),
      #   where the rack rotated about x and y and its top moved 13.9 / 15.3 mm.
      # Found by a random then a local search over these weights, the acceleration corner
      # (0.005 Hz: less phase lag of the transmissibility at 0.01 Hz, so a smaller relative
      # displacement there) and the rattlespace gains, maximizing the smallest margin of
      # check: 0.84 dB (isolation.y); point budgets 11.1 / 11.2 mm, quasi_steady 10.7 mm.
      points:
        - {point: cm, axes: [x, y], weight: {shape: constant, gain: 30.0}}
        - {point: rack_top, axes: [x], weight: {shape: bandpass, low: "0.0015 Hz", high: "0.028 Hz", gain: 10.0}}
        - {point: rack_top, axes: [y], weight: {shape: bandpass, low: "0.0015 Hz", high: "0.028 Hz", gain: 30.0}}
    current: {weight: {shape: zpk, zeros: ["-0.3 Hz", "-400 Hz"], poles: ["-60 Hz", "-3000 Hz"], gain: 214.5}}
  disturbances:
    a_in: {weight: {shape: lowpass, corner: "100 Hz", gain: 1.0e-4}}
    a_d: {weight: {shape: shelf, corner: "0.05 Hz", dc_gain: 1.0, hf_gain: 1.0e-3, gain: 1.0e-2}}
    alpha_d: {weight: {shape: shelf, corner: "0.05 Hz", dc_gain: 1.0, hf_gain: 1.0e-3, gain: 1.0e-2}}
    input: {weight: {shape: highpass, corner: "15 Hz", order: 2, gain: 2.0e-3}}   # A/sqrt(Hz) per coil
  measurements: [rel_pos, rel_rot, acc]
  noise:
    rel_pos: {shape: constant, gain: 1.0e-6}   # m/sqrt(Hz) (controller.position_noise_um_rthz)
    rel_rot: {shape: constant, gain: 1.0e-6}   # rad/sqrt(Hz)
    acc: {shape: constant, gain: 1.0e-5}       # m/s^2/sqrt(Hz) = 1 ug/sqrt(Hz)
  # Mixed H2/H-infinity: H2 = the whole plant (the h2 problem); H-infinity = the input-like
  # force/torque disturbances -> weighted currents (close to the input complementary
  # sensitivity: the robust-stability channel of an input multiplicative uncertainty). The h2
  # design gives that channel 0.2815; gamma 0.26 (0.92 x) is an active bound, solved by the
  # Youla path in ~5.8 s (one BLAS thread): H2 2.73747 against 2.73393 (+0.13 %), channel
  # 0.259992, controller of order 70 (balanced-truncated, verified), check passes (33
  # requirements; input disk 7.50 dB, sampled 7.03 dB, delay margin 4.85 ms; measured
  # 2026-12-24 with the rack-top budget penalties). The basis order search has a budget
  # of work (cutting-plane rounds), not of seconds: the same design on every machine.
  mixed:
    h2: {inputs: [], outputs: []}
    hinf: {inputs: [w.a_d, w.alpha_d], outputs: [z.u]}
    gamma: 0.26     # representative: 0.92 x the h2 design's channel norm
  # Mixed sensitivity (MATLAB mixsyn, `aris-ctl synthesize mixsyn`): a relative-position
  # centering loop from the coil currents to y.rel_pos, S/T at the plant output. W1 asks for
  # |S| < 0.1 below 0.01 Hz (the flotor held centered against quasi-static stator motion), W2
  # prices 1 A against 1 mm, W3 rolls T off above 1 Hz so the loop stays soft where isolation
  # matters. With the implementation lag (design plant) the closed
  # loop reaches ||.||_inf = 0.668 (< 1: every bound met; 0.43 without the lag), but hinf
  # reports gamma 1.56: its gamma test misjudges Y = 0 +- 3e-9 on this plant (known defect,
  # tests/test_mixsyn_config.py). Rotations are left out: from the
  # currents to y.rel_rot at DC gamma cannot go below |W1(0)| (S(0) = 1 in some direction).
  # This is a centering loop, not an isolation design: it has no acceleration feedback, and
  # `aris-ctl check` with it reports a stable loop but fails the isolation requirement
  # (transmissibility +37 dB near 0.07 Hz); use h2/lqg/mixed for isolation.
  mixsyn:
    inputs: [u]
    outputs: [y.rel_pos]
    at: output
    w1: {shape: lowpass, corner: "0.01 Hz", gain: 10.0}
    w2: {shape: constant, gain: 1.0e-3}
    w3: {shape: highpass, corner: "1 Hz", gain: 1.0}
  hinf: {tolerance: 1.0e-4}
  # mu synthesis (`aris-ctl synthesize mu`, D-K iteration over the uncertainty: section below).
  # The H2 weights average over frequency; robust performance is a worst case, so the
  # isolation channel gets the requirement's own shape: a_in (1e-4, 100 Hz low-pass) x this
  # acceleration weight = f / 0.01 Hz = 1 / limit from 0.01 to 10 Hz, rolled off above 20 Hz
  # (where the requirement ends). The performance block is a_in and the sensor noises -> every
  # design output; the accelerometer noise is priced 100 x lower than in the H2 design (in the
  # worst-case block it would otherwise dominate the isolation channel). Representative tuning.
  # solver dgq (the default here): D,G-Q iteration on the Youla parameter of the mixed design
  # (aris_ctl/synthesis/mu_youla.py): the real K/C/force/sensor ranges stay real (D-G
  # scalings), dQ on a 1 Hz Laguerre basis of order 8, guarded (mu_guards.py) so that the
  # disk margins, the nominal isolation and robust-stability mu stay at the mixed design's
  # levels on their grids (each may rise to 0.9 x its peak where it is lower). Measured
  # 2026-12-24 with the rack-top budget penalties, by `aris-ctl robustness` (independent of
  # the synthesis): robust isolation mu 0.913-0.930 (mixed design 0.937-0.970), robust
  # stability mu 0.765 at 0.27 Hz (mixed 0.668: the guards hold the robust-stability points,
  # not the peak between them; margin 1.31 x the ranges), H2 +0.03 %, controller of order
  # 117, check passes (33 requirements); 89 s. A D,G-Q step that fails at 0.97 x the peak is
  # retried at 0.99 x without its cuts (they made the retry infeasible: no step at all on
  # these weights), and the later steps start at 0.99 x. `--solver dk` runs the D-K
  # iteration (options below): it treats the real ranges as complex discs, which alone
  # costs a factor 4.4 here (measured 2026-12-23 on the earlier weights: robust stability of
  # the mixed design at 0.398 Hz: complex mu 1.69 with full D-scales, 1.75 with diagonal
  # ones, mixed real/complex 0.388), and returns its start, the H2 design of these weights
  # on the centre model (complex mu 3.29, verified mixed 3.11; robust isolation 1.178).
  mu:
    solver: dgq
    order: 2
    iterations: 5
    reduce_order: 50
    performance: {inputs: [w.a_in, w.n], outputs: []}
    weights:
      acceleration: {shape: zpk, zeros: ["-0.01 Hz"], poles: ["-10 Hz", "-20 Hz"], gain: 1.2566e+9}
      noise: {rel_pos: {gain: 1.0e-6}, rel_rot: {gain: 1.0e-6}, acc: {gain: 1.0e-7}}
  # LQG (Hampton et al. 1996): the frequency-shaped cost of Gupta (1980). A number is an
  # intensity, a weight spec a filter on that state group (the LQG problem is posed on the model
  # plus the filter states). Constant weights cannot isolate and stay robust at once: the
  # acceleration cost must live in the isolation band and the current cost must rise above the
  # crossover. The state-space translation of the h2 weights: x_c = the accelerometer-filtered
  # a_E (omega_h = 100 Hz, eq. 93), so its filter is the h2 acceleration band; x_a is the
  # flotor displacement at the umbilical point (intensity 56.25 = the rattlespace gain 7.5
  # squared); x_d = theta/2 (eq. 96), so 100 = (2 x 5)^2 is the rotation gain 5. The current
  # weight and the coil disturbance (process_noise.input) are the h2 design's flight-loop
  # recipe (above): sampled 1 kHz loop disk margin 6.9 dB.
  lqg:
    state_weights:
      x_a: 56.25
      x_c: {shape: bandpass, low: "0.005 Hz", high: "3 Hz", gain: 3.0e+4}
      x_d: 100.0
    point_weights:   # the h2 design's point penalties (an intensity is the h2 gain squared)
      - {point: cm, axes: [x, y], weight: 900.0}
      - {point: rack_top, axes: [x], weight: {shape: bandpass, low: "0.0015 Hz", high: "0.028 Hz", gain: 10.0}}
      - {point: rack_top, axes: [y], weight: {shape: bandpass, low: "0.0015 Hz", high: "0.028 Hz", gain: 30.0}}
    current_weight: {shape: zpk, zeros: ["-0.3 Hz", "-400 Hz"], poles: ["-60 Hz", "-3000 Hz"], gain: 214.5}
    process_noise:
      a_in: {shape: lowpass, corner: "100 Hz", gain: 1.0e-4}
      a_d: {shape: shelf, corner: "0.05 Hz", dc_gain: 1.0, hf_gain: 1.0e-3, gain: 1.0e-2}
      alpha_d: {shape: shelf, corner: "0.05 Hz", dc_gain: 1.0, hf_gain: 1.0e-3, gain: 1.0e-2}
      input: {shape: highpass, corner: "15 Hz", order: 2, gain: 2.0e-3}
    sensor_noise: {rel_pos: 1.0e-12, rel_rot: 1.0e-12, acc: 1.0e-10}  # (1 um, 1 urad, 1 ug)^2/Hz

# Requirements judged by `report` and `check` (aris_ctl/analysis/requirements.py). The isolation
# and ISS curves keep their sourced defaults (AIAA 2002-5020; SSP 41000 as PIMS draws it).
requirements:
  budgets:
    rattlespace: 0.5 in      # representative: sway space of a rack-level isolator (~1.3 cm)
    current_limit: 4 A       # representative actuator-amplifier limit (3-sigma current below it)
    sigma: 3
  time_domain:
    scenarios: [crew_pushoff, quasi_steady]   # closed-loop peaks vs rattlespace and current limit

# Implementation facts of the controller (aris_ctl/config/controller.py): check judges the
# delay margin against them (2 x delay + T/2) and samples the loop at this rate. Every value is
# representative: the ARIS flight software rate and latency are not in the seeds.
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
