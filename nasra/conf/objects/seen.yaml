# The paper's parts. A part is kind + dims (+ mass, friction); add one by adding an entry.
name: seen
parts:
  - name: gear
    kind: gear
    dims: {tip_radius: 0.04, root_radius: 0.034, bore_radius: 0.01, thickness: 0.02, teeth: 14.0}
    mass: 0.15
    friction: 0.8
  - name: shaft
    kind: shaft
    dims: {radius: 0.013, length: 0.09}
    mass: 0.1
    friction: 0.8
  - name: housing
    kind: housing
    dims: {outer_radius: 0.035, inner_radius: 0.029, height: 0.04, top_thickness: 0.006}
    mass: 0.2
    friction: 0.8
