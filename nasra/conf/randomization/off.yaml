mass_scale: [1.0, 1.0]
friction_scale: [1.0, 1.0]
size_scale: [1.0, 1.0]
