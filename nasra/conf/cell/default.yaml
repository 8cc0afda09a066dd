# The work cell (schema and meaning of every key: nasra.config.CellConfig).
task: assemble       # assemble (pick and seat) | reach (easy variant: tool to the grasp point, for learning tests)
reach_tol: 0.03      # reach: success distance, m
reach_height: 0.1    # reach: target above the grasp point, m
timestep: 0.002        # physics step, s
action_filter: 0.2     # policies' joint-velocity actions applied as w*a + (1-w)*previous (a first-order filter, 0.18 s at 0.2); 1 = as given (the paper)
action_space: joint    # joint: a policy's six arm entries are joint velocities (the paper); tool: the tool's twist in the world frame
                       # (linear, angular), turned into joint velocities by damped least squares on the arm Jacobian, as a UR's speedl
tool_speed: 0.5        # tool: the linear entries' 1.0 before the policy's joint_speed_scale, m/s (0.25 m/s at the default 0.5)
tool_rate: 2.0         # tool: the angular entries' 1.0 before joint_speed_scale, rad/s
tool_tilt: free        # tool: free, the three angular entries turn the tool; level, the roll and pitch entries are unused and the tool is
                       # turned back to straight down (the yaw entry kept): a held shaft carried tilted cannot enter its sleeve (session 48)
tcp_floor: false       # true: a safety plane for policies' joint-velocity actions: their component that would take the TCP below the height where the open tips touch the table (gripper.MIN_TCP_Z) is projected out; false: the paper
control_hz: 25.0       # policy rate, the paper's 25 Hz -> 20 physics steps per action
horizon_s: 10.0        # episode time limit, s (truncation, not termination)
impratio: 5.0          # elliptic-cone friction impedance ratio: keeps grasps from creeping
integrator: implicit   # implicitfast drops the Coriolis derivatives: a held part spins up and diverges (measured)
seat_layout: fixed     # fixed: each seat at its corner of the fixture (cell.seat_offsets); shuffle: the four seats dealt to the four corners
                       # in a random order per trial seed, the rest of the trial unchanged: a policy trained on the fixed layout
                       # seats 0 of 75 gears with the gear's seat at another corner (reports/README.md, session 53)
seat_clearance: 0.003  # radial clearance of each fixture seat, m
lateral_tol: 0.005     # success: part base within this of the seat axis, m
depth_tol: 0.006       # success: part base within this of the seat height, m
tilt_tol_deg: 10.0     # success: part axis within this of vertical
hold_s: 0.2            # success: seated and released for this long
collision_filter_s: 0.005  # low-pass time constant of the collision force, s
f_limit_n: 140.0       # ISO/TS 15066 hand/finger quasi-static limit, for the safety index
