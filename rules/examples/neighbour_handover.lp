% After the task on the middle plant of a three-plant row (tests/sim/data/row_3.toml): it ended
% with one hypothesis, h1, which left three detections over. In the frames of the two neighbours
% (heights above their stem bases and distances from their axes, mm), with the neighbours'
% three-truss models:
%
%   clingo rules/neighbour.lp rules/examples/neighbour_handover.lp
%
% prints belongs(d2,plant1) (d2 is plant1's lowest truss: fits(d2,plant1,p1_truss1)),
% belongs(d4,plant3) (plant3's middle truss), and unexplained(d7): a three-tomato part of a truss
% at the edge of a view, handed to nobody.
final(h1).
outlier_in(d2, h1).  outlier_in(d4, h1).  outlier_in(d7, h1).
tomatoes(d2, 8).  tomatoes(d4, 8).  tomatoes(d7, 3).
seen_in(d2, plant1, 363, 82).   seen_in(d2, plant3, 363, 518).
seen_in(d4, plant1, 570, 494).  seen_in(d4, plant3, 570, 106).
seen_in(d7, plant1, 700, 470).  seen_in(d7, plant3, 700, 90).
tolerance(20).  tomato_tolerance(1).

abs_range(plant1, p1_truss1, 300, 450).  abs_range(plant1, p1_truss2, 480, 720).
abs_range(plant1, p1_truss3, 660, 980).
abs_range(plant3, p3_truss1, 300, 450).  abs_range(plant3, p3_truss2, 480, 720).
abs_range(plant3, p3_truss3, 660, 980).
radial_range(plant1, p1_truss1, 40, 120).  radial_range(plant1, p1_truss2, 40, 120).
radial_range(plant1, p1_truss3, 40, 120).
radial_range(plant3, p3_truss1, 40, 120).  radial_range(plant3, p3_truss2, 40, 120).
radial_range(plant3, p3_truss3, 40, 120).
tomato_range(plant1, p1_truss1, 6, 10).  tomato_range(plant1, p1_truss2, 6, 10).
tomato_range(plant1, p1_truss3, 6, 10).
tomato_range(plant3, p3_truss1, 6, 10).  tomato_range(plant3, p3_truss2, 6, 10).
tomato_range(plant3, p3_truss3, 6, 10).
