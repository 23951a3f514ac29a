% The two hypotheses association.lp finds for three_truss_two_detections.lp, as the world model
% hands them back (family f1). Where must the missing truss be under each?
%
%   clingo rules/prediction.lp rules/examples/three_truss_two_hypotheses.lp
%
% prints predicted(h1,truss3,825,965)
%        predicted(h2,truss1,280,305)
#include "three_truss_two_detections.lp".
hypothesis(h1, f1).  assoc(h1, d1, truss1).  assoc(h1, d2, truss2).
hypothesis(h2, f1).  assoc(h2, d1, truss2).  assoc(h2, d2, truss3).
