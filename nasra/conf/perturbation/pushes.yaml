# Random external pushes on arm links during execution (paper 4.1).
rate_hz: 0.3             # mean pushes per second (Poisson); 0 switches them off
force_n: [5.0, 25.0]     # magnitude range, N
duration_s: 0.15         # each push lasts this long, s
links: [link3, link4, link5]
