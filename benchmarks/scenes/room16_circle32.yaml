# A 16x16 closed room (walls two voxels thick), a 32-direction table, one pixel: the 25-qubit
# circle:32 oracle of issue 9 (Aer's 2^25 statevector did not finish in 500 s).
name: room16_circle32
size: [16, 16]
steps: 5
directions: circle:32
materials:
  air:   {type: air}
  gray:  {type: lambertian, reflectance: 0.75}
  light: {type: lambertian, reflectance: 1.0, emission: 1.0}
legend: {".": air, "g": gray, "L": light}
layers:
  - |
    ggggggLLLLgggggg
    ggggggLLLLgggggg
    gg............gg
    gg............gg
    gg............gg
    gg............gg
    gg............gg
    gg............gg
    gg............gg
    gg............gg
    gg............gg
    gg............gg
    gg............gg
    gg............gg
    gggggggggggggggg
    gggggggggggggggg
normals:
  - {at: [0, 0], normal: [1, 1]}
  - {at: [1, 0], normal: [0, 1]}
  - {at: [2, 0], normal: [0, 1]}
  - {at: [3, 0], normal: [0, 1]}
  - {at: [4, 0], normal: [0, 1]}
  - {at: [5, 0], normal: [0, 1]}
  - {at: [6, 0], normal: [0, 1]}
  - {at: [7, 0], normal: [0, 1]}
  - {at: [8, 0], normal: [0, 1]}
  - {at: [9, 0], normal: [0, 1]}
  - {at: [10, 0], normal: [0, 1]}
  - {at: [11, 0], normal: [0, 1]}
  - {at: [12, 0], normal: [0, 1]}
  - {at: [13, 0], normal: [0, 1]}
  - {at: [14, 0], normal: [0, 1]}
  - {at: [15, 0], normal: [-1, 1]}
  - {at: [0, 1], normal: [1, 0]}
  - {at: [15, 1], normal: [-1, 0]}
  - {at: [0, 2], normal: [1, 0]}
  - {at: [15, 2], normal: [-1, 0]}
  - {at: [0, 3], normal: [1, 0]}
  - {at: [15, 3], normal: [-1, 0]}
  - {at: [0, 4], normal: [1, 0]}
  - {at: [15, 4], normal: [-1, 0]}
  - {at: [0, 5], normal: [1, 0]}
  - {at: [15, 5], normal: [-1, 0]}
  - {at: [0, 6], normal: [1, 0]}
  - {at: [15, 6], normal: [-1, 0]}
  - {at: [0, 7], normal: [1, 0]}
  - {at: [15, 7], normal: [-1, 0]}
  - {at: [0, 8], normal: [1, 0]}
  - {at: [15, 8], normal: [-1, 0]}
  - {at: [0, 9], normal: [1, 0]}
  - {at: [15, 9], normal: [-1, 0]}
  - {at: [0, 10], normal: [1, 0]}
  - {at: [15, 10], normal: [-1, 0]}
  - {at: [0, 11], normal: [1, 0]}
  - {at: [15, 11], normal: [-1, 0]}
  - {at: [0, 12], normal: [1, 0]}
  - {at: [15, 12], normal: [-1, 0]}
  - {at: [0, 13], normal: [1, 0]}
  - {at: [15, 13], normal: [-1, 0]}
  - {at: [0, 14], normal: [1, 0]}
  - {at: [15, 14], normal: [-1, 0]}
  - {at: [0, 15], normal: [1, -1]}
  - {at: [1, 15], normal: [0, -1]}
  - {at: [2, 15], normal: [0, -1]}
  - {at: [3, 15], normal: [0, -1]}
  - {at: [4, 15], normal: [0, -1]}
  - {at: [5, 15], normal: [0, -1]}
  - {at: [6, 15], normal: [0, -1]}
  - {at: [7, 15], normal: [0, -1]}
  - {at: [8, 15], normal: [0, -1]}
  - {at: [9, 15], normal: [0, -1]}
  - {at: [10, 15], normal: [0, -1]}
  - {at: [11, 15], normal: [0, -1]}
  - {at: [12, 15], normal: [0, -1]}
  - {at: [13, 15], normal: [0, -1]}
  - {at: [14, 15], normal: [0, -1]}
  - {at: [15, 15], normal: [-1, -1]}
pixels: {cells: [[7, 4]]}
