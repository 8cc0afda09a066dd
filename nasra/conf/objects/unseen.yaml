# Unseen shapes (paper 5.3): cylinders and spheres over ranges of radii, seated in the cradle.
# Mass from density 1000 kg/m^3 (mass omitted).
name: unseen
parts:
  - name: cylinder_r15
    kind: cylinder
    dims: {radius: 0.015, height: 0.06}
    friction: 0.8
  - name: cylinder_r20
    kind: cylinder
    dims: {radius: 0.02, height: 0.06}
    friction: 0.8
  - name: cylinder_r25
    kind: cylinder
    dims: {radius: 0.025, height: 0.06}
    friction: 0.8
  - name: cylinder_r30
    kind: cylinder
    dims: {radius: 0.03, height: 0.06}
    friction: 0.8
  - name: sphere_r20
    kind: sphere
    dims: {radius: 0.02}
    friction: 0.8
  - name: sphere_r25
    kind: sphere
    dims: {radius: 0.025}
    friction: 0.8
  - name: sphere_r30
    kind: sphere
    dims: {radius: 0.03}
    friction: 0.8
  - name: sphere_r35
    kind: sphere
    dims: {radius: 0.035}
    friction: 0.8
