% The decision after skill_b looked for truss1 of h2 (260-320 mm) and saw nothing there.
%
%   clingo rules/decide.lp rules/examples/decide_after_empty_look.lp
%
% prints refuted(h2,look1,truss1), concluded(h1), continue, and one plan left:
% plan(skill_b,h1,truss3) (h1 is the only possible world, but truss3 is still unseen).
#include "decide_after_scan.lp".
executed(skill_b).
looked(look1, 260, 320).
empty(look1, 260, 320).
