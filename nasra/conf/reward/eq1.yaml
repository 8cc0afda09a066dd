# Eq. 1: R = w1*R_task - w2*||F_col||^2 - w3*||delta a||^2 + w4*I_success (weights >= 0).
w1: 1.0     # R_task: negative staged distance to the current target (grasp pose, then seat), per m
w2: 1.0e-4  # squared collision force, per N^2 (45 N -> 0.2 per step)
w3: 0.01    # squared action change, per step
w4: 50.0    # sparse success reward
tilt_length: 0.1     # R_task to the target pose, not only position: the tool's tilt from straight down counts this many m per rad (0: position only, the paper); 0.1 ~ the fingers' length
collision_linear: 0.0  # not in Eq. 1 (0: off): minus this per N of F_col on each step (bites on 1-10 N contacts, which w2's squared term barely charges)
hold_potential: 0.0  # not in Eq. 1 (0: off): potential-based shaping c*(Phi(s')-Phi(s)), Phi = 1 while the part is held; leaves the optimal policy unchanged
seat_when_lifted: false  # the seat term moves only while the held part is off the table: dragging it along the table earns nothing (needs unheld_seat at_release or no_gain)
grasp_term: first_stage  # R_task's tool-to-grasp-pose distance: first_stage (until held, the paper) or both_stages (while held too: an off-centre grasp costs its offset through the carry)
seat_approach_height: 0.0  # m, 0: off (the paper's straight line): outside the seat's lateral tolerance R_task's seat distance runs via the point this high above the seat (lift over the 3.5 cm pin, then down)
seat_path: euclid    # seat_approach_height's leg to the point above the seat: euclid (straight line) or manhattan (lateral to the axis + height from that point: centring earns 1:1 at any height)
grasp_fingers: 2     # fingers on the part for R_task's hand-over to the seat stage: 2 (a pinch counts) or 3 (only an enveloping grasp: a pinch, or a two-finger push, earns nothing)
failure: absorbing   # a failure (part off the table): absorbing (w1 R_task, and any seat-precision cost, charged for the steps left) or end (rewards stop, the paper; with R_task < 0 every step, failing early pays)
unheld_seat: at_release  # R_task's seat term while the part is not held: at_release (frozen at the last held step), no_gain (the worse of frozen and current: a part that falls away after a release costs; from scratch, seed 0: 0.0 % seen at 122 N mean peak, reports/README.md session 31) or current (the paper; pushing the part counts)
seat_precision: 0.0  # not in Eq. 1 (0: off): weight of the cost tanh(d / seat_precision_scale) on R_task's seat distance d: steep near the seat, where R_task's linear distance earns as little per cm as the carry
seat_precision_scale: 0.05  # m: the precision cost is 0.76 of its weight at this distance, 0.96 at twice it
grasp_precision: 0.0  # not in Eq. 1 (0: off): weight of the cost tanh(d / grasp_precision_scale) on the tool-to-grasp-pose distance d until the part is held (0 after): steep over the reach's last cm
grasp_precision_scale: 0.02  # m: as seat_precision_scale, for the grasp-precision cost
approach_stiffness: 0.0  # not in Eq. 1 (0: off): weight of the cost alpha * tanh(d / approach_stiffness_scale) until the part is held (alpha in [0, 1], d tool to grasp pose): the paper's compliant approach, closing short of the part pays
approach_stiffness_scale: 0.02  # m: the cost is 0.76 alpha this far from the grasp pose
