% The three-truss plant of tests/data/contradicting_spacing.ttl (mm): truss3 is 900-950 above
% truss2, but their windows are only about 200 apart.
truss(truss1, 1).  abs_range(truss1, 300, 450).
truss(truss2, 2).  abs_range(truss2, 480, 720).
truss(truss3, 3).  abs_range(truss3, 660, 980).
spacing(truss1, truss2, 180, 280).
spacing(truss2, truss3, 900, 950).
