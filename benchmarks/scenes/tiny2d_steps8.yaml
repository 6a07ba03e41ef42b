# tiny2d with an 8-step walk: the 24-qubit oracle of issue 9 (exact mode stalled on Aer).
name: tiny2d_steps8
size: [4, 4]
steps: 8
directions: compass8
materials:
  air:    {type: air}
  gray:   {type: lambertian, reflectance: 0.75}
  red:    {type: lambertian, reflectance: [0.5, 0.0, 0.0]}
  green:  {type: lambertian, reflectance: [0.0, 0.5, 0.0]}
  blue:   {type: lambertian, reflectance: [0.0, 0.0, 0.5]}
  light:  {type: lambertian, reflectance: 0.75, emission: 1.0}
  corner: {type: specular, reflectance: 0.75}
legend: {".": air, "g": gray, "r": red, "G": green, "b": blue, "L": light, "c": corner}
layers:
  - |
    cgLc
    g..r
    L..r
    cbGc
pixels: {cells: [[1, 1], [2, 2]]}
