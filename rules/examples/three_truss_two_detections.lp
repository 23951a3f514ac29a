% Two trusses seen 200 mm apart, both where truss1/truss2 and where truss2/truss3 overlap:
% the paper's Fig. 6, two hypotheses.
%
%   clingo rules/association.lp rules/examples/three_truss_two_detections.lp --opt-mode=optN 0
%
% prints, after "Optimization: 1" is proven, the two optimal matchings
%   assign(d1,truss1) assign(d2,truss2) outlier(d3)    (truss3 missing)
%   assign(d1,truss2) assign(d2,truss3) outlier(d3)    (truss1 missing)
% (d3 hangs 220 mm from the stem axis: a truss of the neighbouring plant).
#include "three_truss_plant.lp".
detection(d1, 465, 80).
detection(d2, 665, 85).
detection(d3, 560, 220).
