% The four-truss plant of the paper's situation 4 (mm).
truss(truss1, 1).  abs_range(truss1, 300, 450).   radial_range(truss1, 40, 140).
truss(truss2, 2).  abs_range(truss2, 480, 730).   radial_range(truss2, 40, 140).
truss(truss3, 3).  abs_range(truss3, 660, 1010).  radial_range(truss3, 40, 140).
truss(truss4, 4).  abs_range(truss4, 840, 1290).  radial_range(truss4, 40, 140).
spacing(truss1, truss2, 180, 280).
spacing(truss2, truss3, 180, 280).
spacing(truss3, truss4, 180, 280).
tolerance(20).
