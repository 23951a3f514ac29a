% association.lp - match the SET of truss detections to the model trusses.
%
% Every answer set is one matching: injective and partial (a detection is at most one truss, a
% truss is at most one detection). The optimal answer sets (fewest outliers) are the hypotheses.
% All lengths are integers in millimetres; identifiers may be constants (t1) or strings (IRIs).
%
%   clingo association.lp FACTS.lp --opt-mode=optN 0
%
% and keep only the answers found after the optimum is proven (in Python: optimality_proven).
% Nothing but assign/2 is chosen, so the answer sets need no projection.
%
% Input
%   truss(T, Rank)            model truss T; Rank 1 is the lowest on the stem.
%   abs_range(T, Lo, Hi)      height of T's centre above the stem base (a truss without one has
%                             no candidate detection).
%   spacing(T1, T2, Lo, Hi)   optional: T2 is the next truss above T1, z(T2) - z(T1) in [Lo, Hi].
%   radial_range(T, Lo, Hi)   optional: horizontal distance of T's centre from the stem axis.
%   detection(D, Z, R)        optional: truss detection D, Z above the stem base, R from the
%                             stem axis (with none, the one matching leaves every truss missing).
%   tolerance(Tol)            optional, default 0: measurement tolerance that widens every range.
%   empty(E, Lo, Hi)          optional: a targeted look E saw no truss at heights [Lo, Hi].
%
% Output
%   assign(D, T)              detection D is model truss T.
%   outlier(D)                detection D is no model truss (another plant, a false positive).
%   missing(T)                no detection is model truss T.
%
% Semantics
%   - D is a candidate for T if Z is in abs_range(T) +- Tol and, if T has one, R is in
%     radial_range(T) +- Tol.
%   - If D1 is Ti and D2 is Tj, Ti below Tj, then z(D2) - z(D1) lies in gap(Ti, Tj) +- Tol; ranks
%     without a chain of spacings between them only keep their order (z(D2) - z(D1) >= -Tol).
%   - The predicted range of a missing truss T under a matching is the one prediction.lp computes:
%     [max(abs Lo, z(Dk) + gap Lo(Tk, T), z(Dm) - gap Hi(T, Tm)) - Tol,
%      min(abs Hi, z(Dk) + gap Hi(Tk, T), z(Dm) - gap Lo(T, Tm)) + Tol]
%     over the matched trusses Tk below and Tm above T. A matching is forbidden if that range is
%     empty or lies inside an empty(E, ELo, EHi) region.
%   - #minimize the number of outliers.
%
% Why the predicted range is not an output here: an exact min/max over every matched neighbour,
% grounded for every possible matching, costs hundreds of thousands of ground rules for 20 trusses.
% Instead the two forbidding conditions are grounded as comparisons against single bounds (linear),
% and prediction.lp computes the ranges of the chosen hypotheses, where the matching is a fact.

#include "geometry.lp".

#defined radial_range/3.
#defined detection/3.
#defined empty/3.

% --- Candidates (no choice involved, so all of this is computed while grounding) -------------

off_axis(D, T) :- detection(D, _, R), radial_range(T, Lo, _), tol(Tol), R < Lo - Tol.
off_axis(D, T) :- detection(D, _, R), radial_range(T, _, Hi), tol(Tol), R > Hi + Tol.

fits(D, T) :-
    detection(D, Z, _), truss(T, _), abs_range(T, Lo, Hi), tol(Tol),
    Lo - Tol <= Z, Z <= Hi + Tol, not off_axis(D, T).

% D as T would leave truss T2 no room inside T2's absolute range: then T2 can neither be matched
% (the relation to D would fail) nor be missing (its predicted range would be empty).
cramped(D, T) :-
    fits(D, T), detection(D, Z, _), gap(T, T2, GLo, GHi), abs_range(T2, ALo, AHi), tol(Tol),
    Z + GLo - Tol > AHi + Tol.
cramped(D, T) :-
    fits(D, T), detection(D, Z, _), gap(T, T2, GLo, GHi), abs_range(T2, ALo, AHi), tol(Tol),
    Z + GHi + Tol < ALo - Tol.
cramped(D, T) :-
    fits(D, T), detection(D, Z, _), gap(T2, T, GLo, GHi), abs_range(T2, ALo, AHi), tol(Tol),
    Z - GHi - Tol > AHi + Tol.
cramped(D, T) :-
    fits(D, T), detection(D, Z, _), gap(T2, T, GLo, GHi), abs_range(T2, ALo, AHi), tol(Tol),
    Z - GLo + Tol < ALo - Tol.

cand(D, T) :- fits(D, T), not cramped(D, T).

% Pairs of candidates that cannot both hold: their height difference breaks the relation.
conflict(D1, T1, D2, T2) :-
    cand(D1, T1), cand(D2, T2), D1 != D2, gap(T1, T2, Lo, _),
    detection(D1, Z1, _), detection(D2, Z2, _), tol(Tol), Z2 - Z1 < Lo - Tol.
conflict(D1, T1, D2, T2) :-
    cand(D1, T1), cand(D2, T2), D1 != D2, gap(T1, T2, _, Hi),
    detection(D1, Z1, _), detection(D2, Z2, _), tol(Tol), Z2 - Z1 > Hi + Tol.
conflict(D1, T1, D2, T2) :-
    cand(D1, T1), cand(D2, T2), D1 != D2, truss(T1, R1), truss(T2, R2), R1 < R2,
    not linked(T1, T2), detection(D1, Z1, _), detection(D2, Z2, _), tol(Tol), Z2 - Z1 < -Tol.

% --- The matching --------------------------------------------------------------------------

{ assign(D, T) : cand(D, T) } 1 :- detection(D, _, _).
:- truss(T, _), 2 { assign(D, T) : cand(D, T) }.
:- conflict(D1, T1, D2, T2), assign(D1, T1), assign(D2, T2).

matched(D) :- assign(D, _).
found(T) :- assign(_, T).
outlier(D) :- detection(D, _, _), not matched(D).
missing(T) :- truss(T, _), not found(T).

% --- Negative evidence -----------------------------------------------------------------------
% The predicted range [Lo, Hi] of missing T lies inside [ELo, EHi] iff some lower bound of T
% reaches ELo (Lo >= ELo) and some upper bound of T stays below EHi (Hi <= EHi).

lo_inside(T, E) :- empty(E, ELo, _), abs_range(T, A, _), tol(Tol), A - Tol >= ELo.
lo_inside(T, E) :-
    empty(E, ELo, _), assign(D, Tk), gap(Tk, T, G, _), detection(D, Z, _), tol(Tol),
    Z + G - Tol >= ELo.
lo_inside(T, E) :-
    empty(E, ELo, _), assign(D, Tm), gap(T, Tm, _, G), detection(D, Z, _), tol(Tol),
    Z - G - Tol >= ELo.

hi_inside(T, E) :- empty(E, _, EHi), abs_range(T, _, A), tol(Tol), A + Tol <= EHi.
hi_inside(T, E) :-
    empty(E, _, EHi), assign(D, Tk), gap(Tk, T, _, G), detection(D, Z, _), tol(Tol),
    Z + G + Tol <= EHi.
hi_inside(T, E) :-
    empty(E, _, EHi), assign(D, Tm), gap(T, Tm, G, _), detection(D, Z, _), tol(Tol),
    Z - G + Tol <= EHi.

:- missing(T), abs_range(T, _, _), lo_inside(T, E), hi_inside(T, E).

#minimize { 1, D : outlier(D) }.

#show assign/2.
#show outlier/1.
#show missing/1.
