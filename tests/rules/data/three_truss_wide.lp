% The three-truss plant with absolute ranges so wide that only the spacings constrain (mm).
truss(truss1, 1).  abs_range(truss1, 0, 2000).  radial_range(truss1, 40, 140).
truss(truss2, 2).  abs_range(truss2, 0, 2000).  radial_range(truss2, 40, 140).
truss(truss3, 3).  abs_range(truss3, 0, 2000).  radial_range(truss3, 40, 140).
spacing(truss1, truss2, 180, 280).
spacing(truss2, truss3, 180, 280).
tolerance(20).
