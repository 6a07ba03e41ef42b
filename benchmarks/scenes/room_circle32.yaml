# An 8x8 closed room with a 32-direction table, one pixel: issue 9's 25-qubit circle:32 oracle.
name: room_circle32
size: [8, 8]
steps: 3
directions: circle:32
materials:
  air:   {type: air}
  gray:  {type: lambertian, reflectance: 0.75}
  light: {type: lambertian, reflectance: 1.0, emission: 1.0}
legend: {".": air, "g": gray, "L": light}
layers:
  - |
    gggLLggg
    g......g
    g......g
    L......L
    g......g
    g......g
    g......g
    gggggggg
pixels: {cells: [[3, 4]]}
