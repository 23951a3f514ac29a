% evidence.lp - when a range lies inside a region the camera looked at: stated once.
%
% A library part, #included by association.lp (a matching may not leave a truss missing where a
% look saw nothing) and hypotheses.lp (such a hypothesis is refuted; and a look is not repeated
% where one was already aimed: looked_at/2, which skill_plan.lp reads). No #show of its own;
% lengths in millimetres.
%
% Input
%   range_lo(X, V)            one lower bound of the range of X (the range starts at the largest;
%                             matching.lp derives them for a missing truss).
%   range_hi(X, V)            one upper bound (the range ends at the smallest).
%   predicted(H, T, Lo, Hi)   optional: a stored prediction, i.e. bounds Lo and Hi of X = (H, T).
%   looked(E, Lo, Hi)         optional: a targeted look E covered heights [Lo, Hi].
%   empty(E, Lo, Hi)          optional: and saw no truss there (negative evidence).
%
% Output
%   region(E, Lo, Hi)         a region some look covered (looked or empty).
%   inside(X, E)              the range of X lies inside region E: its largest lower bound
%                             reaches E's bottom and its smallest upper bound stays within E's top,
%                             i.e. some lower bound reaches and some upper bound stays within.

#defined range_lo/2.
#defined range_hi/2.
#defined predicted/4.
#defined looked/3.
#defined empty/3.

range_lo((H, T), Lo) :- predicted(H, T, Lo, _).
range_hi((H, T), Hi) :- predicted(H, T, _, Hi).

region(E, Lo, Hi) :- looked(E, Lo, Hi).
region(E, Lo, Hi) :- empty(E, Lo, Hi).

lo_inside(X, E) :- range_lo(X, V), region(E, Lo, _), V >= Lo.
hi_inside(X, E) :- range_hi(X, V), region(E, _, Hi), V <= Hi.
inside(X, E) :- lo_inside(X, E), hi_inside(X, E).
