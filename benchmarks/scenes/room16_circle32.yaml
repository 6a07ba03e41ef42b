# A 16x16 closed room, a 32-direction table, one pixel: issue 9's 25-qubit circle:32 oracle
# (Aer's 2^25 statevector did not finish in 500 s).
name: room16_circle32
size: [16, 16]
steps: 4
directions: circle:32
materials:
  air:   {type: air}
  gray:  {type: lambertian, reflectance: 0.75}
  light: {type: lambertian, reflectance: 1.0, emission: 1.0}
legend: {".": air, "g": gray, "L": light}
layers:
  - |
    ggggggLLLLgggggg
    g..............g
    g..............g
    g..............g
    g..............g
    g..............g
    g..............g
    g..............g
    g..............g
    g..............g
    g..............g
    g..............g
    g..............g
    g..............g
    g..............g
    gggggggggggggggg
pixels: {cells: [[7, 3]]}
