# A 4x4 room with a glossy floor (reciprocal Phong lobe, exponent 20), cosine-weighted Lambertian walls,
# a light in the ceiling and mirror corners.  Neither the glossy nor the cosine lobe has a unitary coin,
# so the scene uses the history walk, whose exact value is the classical path integral.
name: glossy2d
size: [4, 4]
steps: 2
directions: compass8
walk: history
materials:
  air:    {type: air}
  wall:   {type: lambertian, lobe: cosine, reflectance: 0.8}
  red:    {type: lambertian, lobe: cosine, reflectance: [0.9, 0.2, 0.1]}
  light:  {type: lambertian, reflectance: 0.5, emission: [3.0, 3.0, 2.5]}
  floor:  {type: glossy, exponent: 20, reflectance: 0.9}
  corner: {type: specular, reflectance: 0.6}
legend: {".": air, "w": wall, "r": red, "L": light, "f": floor, "c": corner}
layers:
  - |
    cLLc
    r..w
    r..w
    cffc
