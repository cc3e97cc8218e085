// A clamped-clamped silicon nanostring (1 mm x 0.6 um x 0.4 um, SI units) for ssmkit's 10^6-DOF
// stretch case (data/configs/mems-string-tet10.yaml): a box meshed by Gmsh into structured
// tetrahedra (transfinite: nx x ny x nz cells, each split into tetrahedra), raised to tet10 by the
// config's mesh.order = 2. The sizes and cell counts are DefineConstant[] parameters, so a config
// sets them (mesh: {file: mems-string-tet10.geo, parameters: {nx: 4800}}). Gmsh's built-in kernel:
// OpenCASCADE's tolerances are not made for micrometre sides in metres.
DefineConstant[
  L = {1.0e-3, Name "Parameters/L"},
  b = {0.6e-6, Name "Parameters/b"},
  t = {0.4e-6, Name "Parameters/t"},
  nx = {4800, Name "Parameters/nx"},
  ny = {3, Name "Parameters/ny"},
  nz = {2, Name "Parameters/nz"}
];
Point(1) = {0, 0, 0};  Point(2) = {L, 0, 0};  Point(3) = {L, b, 0};  Point(4) = {0, b, 0};
Point(5) = {0, 0, t};  Point(6) = {L, 0, t};  Point(7) = {L, b, t};  Point(8) = {0, b, t};
Line(1) = {1, 2};  Line(2) = {4, 3};  Line(3) = {5, 6};  Line(4) = {8, 7};    // along x
Line(5) = {1, 4};  Line(6) = {2, 3};  Line(7) = {5, 8};  Line(8) = {6, 7};    // along y
Line(9) = {1, 5};  Line(10) = {2, 6}; Line(11) = {4, 8}; Line(12) = {3, 7};   // along z
Curve Loop(1) = {5, 11, -7, -9};   Plane Surface(1) = {1};   // x = 0
Curve Loop(2) = {6, 12, -8, -10};  Plane Surface(2) = {2};   // x = L
Curve Loop(3) = {1, 10, -3, -9};   Plane Surface(3) = {3};   // y = 0
Curve Loop(4) = {2, 12, -4, -11};  Plane Surface(4) = {4};   // y = b
Curve Loop(5) = {1, 6, -2, -5};    Plane Surface(5) = {5};   // z = 0
Curve Loop(6) = {3, 8, -4, -7};    Plane Surface(6) = {6};   // z = t
Surface Loop(1) = {1, 2, 3, 4, 5, 6};
Volume(1) = {1};
Transfinite Curve{1, 2, 3, 4} = nx + 1;
Transfinite Curve{5, 6, 7, 8} = ny + 1;
Transfinite Curve{9, 10, 11, 12} = nz + 1;
Transfinite Surface{1} = {1, 4, 8, 5};
Transfinite Surface{2} = {2, 3, 7, 6};
Transfinite Surface{3} = {1, 2, 6, 5};
Transfinite Surface{4} = {4, 3, 7, 8};
Transfinite Surface{5} = {1, 2, 3, 4};
Transfinite Surface{6} = {5, 6, 7, 8};
Transfinite Volume{1} = {1, 2, 3, 4, 5, 6, 7, 8};
Physical Surface("clamp_left") = {1};
Physical Surface("clamp_right") = {2};
Physical Volume("string") = {1};
