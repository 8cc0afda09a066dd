# Domain randomization of the part, per episode; [1.0, 1.0] switches a range off.
mass_scale: [0.8, 1.2]
friction_scale: [0.8, 1.2]
size_scale: [0.97, 1.03]
