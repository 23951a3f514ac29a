% One decision of the query machine after the region scan found two trusses 200 mm apart
% (three_truss_two_hypotheses.lp, with the predictions of prediction.lp).
%
%   clingo rules/decide.lp rules/examples/decide_after_scan.lp
%
% prints continue, plan(skill_b,h1,truss3) and plan(skill_b,h2,truss1) with their targets:
% look for truss3 at 825-965 mm (if h1 holds) and for truss1 at 280-305 mm (if h2 holds);
% next(skill_b,h2,truss1) runs first, as truss1 is the lowest.
skill(skill_a).  capability(skill_a, region_scan).
skill(skill_b).  capability(skill_b, targeted_look).
truss(truss1, 1).  truss(truss2, 2).  truss(truss3, 3).
required(truss1).  required(truss2).  required(truss3).
executed(skill_a).
detected(d1).  detected(d2).
current(f1).  used(f1, d1).  used(f1, d2).

hypothesis(h1, f1).  assoc(h1, d1, truss1).  assoc(h1, d2, truss2).
predicted(h1, truss3, 825, 965).
hypothesis(h2, f1).  assoc(h2, d1, truss2).  assoc(h2, d2, truss3).
predicted(h2, truss1, 280, 305).
