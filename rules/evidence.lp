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
%   empty(E, Lo, Hi)          optional: and saw no truss there.
%   view_set(E, V)            optional: the look of E used viewpoint set V: arc (all the look's
%                             viewpoints, around the truss), side(D) (one viewpoint, from
%                             azimuth D degrees) or above(D) (that one from higher up, aimed
%                             down: one side too). A region without one counts as arc: so does
%                             the window of a known truss that a region scan saw empty and
%                             clear from the front - the depth there reached where the truss
%                             hung, nothing nearer (skills/scan.py) - so no leaf hid it.
%
% Output
%   one_sided(E)              the look of E saw from one side only.
%   evident(E, Lo, Hi)        negative evidence: heights seen empty from more than one side, so
%                             that a leaf hiding a truss from one side cannot fake it - by a look
%                             all around (E a region), or by one-sided looks from two sides
%                             (E = both(E1, E2), where both saw nothing) - or seen empty and
%                             clear, where no leaf stood in front.
%   region(E, Lo, Hi)         a region some look covered (looked, or seen empty as evidence).
%   inside(X, E)              the range of X lies inside region E: its largest lower bound
%                             reaches E's bottom and its smallest upper bound stays within E's top,
%                             i.e. some lower bound reaches and some upper bound stays within.

#defined range_lo/2.
#defined range_hi/2.
#defined predicted/4.
#defined looked/3.
#defined empty/3.
#defined view_set/2.

range_lo((H, T), Lo) :- predicted(H, T, Lo, _).
range_hi((H, T), Hi) :- predicted(H, T, _, Hi).

one_sided(E) :- view_set(E, side(_)).
one_sided(E) :- view_set(E, above(_)).
evident(E, Lo, Hi) :- empty(E, Lo, Hi), not one_sided(E).
sides(E1, E2) :- empty(E1, _, _), view_set(E1, side(A)), empty(E2, _, _), view_set(E2, side(B)), A < B.
both_lo(E1, E2, Lo1) :- sides(E1, E2), empty(E1, Lo1, _), empty(E2, Lo2, _), Lo1 >= Lo2.
both_lo(E1, E2, Lo2) :- sides(E1, E2), empty(E1, Lo1, _), empty(E2, Lo2, _), Lo2 > Lo1.
both_hi(E1, E2, Hi1) :- sides(E1, E2), empty(E1, _, Hi1), empty(E2, _, Hi2), Hi1 <= Hi2.
both_hi(E1, E2, Hi2) :- sides(E1, E2), empty(E1, _, Hi1), empty(E2, _, Hi2), Hi2 < Hi1.
evident(both(E1, E2), L, U) :- both_lo(E1, E2, L), both_hi(E1, E2, U), L <= U.

region(E, Lo, Hi) :- looked(E, Lo, Hi).
region(E, Lo, Hi) :- evident(E, Lo, Hi).

lo_inside(X, E) :- range_lo(X, V), region(E, Lo, _), V >= Lo.
hi_inside(X, E) :- range_hi(X, V), region(E, _, Hi), V <= Hi.
inside(X, E) :- lo_inside(X, E), hi_inside(X, E).
