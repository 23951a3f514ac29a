% association.lp - match the SET of truss detections to the model trusses.
%
% Every answer set is one matching: injective and partial (a detection is at most one truss, a
% truss is at most one detection). The optimal answer sets (fewest outliers) are the hypotheses.
% All lengths are integers in millimetres; identifiers may be constants (t1) or strings (IRIs).
%
%   clingo association.lp FACTS.lp --opt-mode=optN 0 [--opt-strategy=usc]
%
% and keep only the answers found once the optimum is proven (in Python: optimality_proven).
% The core-guided strategy (usc) gives the same answers, much sooner for large cases.
% Nothing but assign/2 is chosen, so the answer sets need no projection.
%
% Input
%   truss(T, Rank)            model truss T; Rank 1 is the lowest on the stem.
%   abs_range(T, Lo, Hi)      height of T's centre above the stem base (a truss without one has
%                             no candidate detection and no predicted range).
%   spacing(T1, T2, Lo, Hi)   optional: T2 is the next truss above T1, z(T2) - z(T1) in [Lo, Hi].
%   radial_range(T, Lo, Hi)   optional: horizontal distance of T's centre from the stem axis.
%   detection(D, Z, R)        optional: truss detection D, Z above the stem base, R from the stem
%                             axis (with none, the one matching leaves every truss missing).
%   tolerance(Tol)            optional, default 0: measurement tolerance that widens every range.
%   empty(E, Lo, Hi)          optional: a targeted look E saw no truss at heights [Lo, Hi].
%   tomato_range(T, Lo, Hi)   optional: a truss T carries Lo..Hi tomatoes.
%   tomatoes(D, N)            optional: detection D is a cluster of N tomatoes.
%   tomato_tolerance(K)       optional, default 0: tomatoes a cluster may count beyond Hi
%                             (a tomato tracked twice across viewpoints).
%   harvestable(T)            optional: T is a known truss of a revisited plant (revisit.lp); a
%                             region seen empty where T should be says harvested, and forbids
%                             no matching.
%   open_slot(T)              optional: T is a slot a new truss may fill (revisit.lp); likewise,
%                             unless the matching fills a slot above T (a truss sets above the
%                             one below it).
%
% Output
%   assign(D, T)              detection D is model truss T.
%   outlier(D)                detection D is no model truss (another plant, a false positive).
%   (missing trusses are not shown: matching.lp derives them wherever they are needed, as
%   missing(matching, T) here and missing(H, T) for the stored hypotheses.)
%
% Semantics
%   - D is a candidate for T if Z is in abs_range(T) +- Tol and, if T has one, R is in
%     radial_range(T) +- Tol, and, if both are known, D counts at most Hi + K tomatoes: a cluster
%     with more is two trusses merged (only the upper bound is used: hidden tomatoes are missed,
%     so a cluster may count fewer than a truss carries).
%   - If D1 is Ti and D2 is Tj, Ti below Tj, then z(D2) - z(D1) lies in gap(Ti, Tj) +- 2 Tol (the
%     sums of the spacings from Ti to Tj); ranks without a chain of spacings between them only
%     keep their order (z(D2) - z(D1) >= -Tol).
%   - The predicted range of a missing truss T under a matching is the one prediction.lp computes:
%       [max(abs Lo, z(Dk) + gap Lo(Tk, T), z(Dm) - gap Hi(T, Tm)) - Tol,
%        min(abs Hi, z(Dk) + gap Hi(Tk, T), z(Dm) - gap Lo(T, Tm)) + Tol]
%     over the matched trusses Tk below and Tm above T (matching.lp states it once). A matching
%     is forbidden if that range is empty (Lo > Hi) or lies inside an empty(E, ELo, EHi) region
%     (ELo <= Lo, Hi <= EHi; evidence.lp states it once), unless T is harvestable, or an open
%     slot with no slot above it filled.
%   - Minimise the number of outliers.
%
% Why the predicted range is no output here: an exact max/min over every matched neighbour,
% grounded for every possible matching, costs hundreds of thousands of ground rules at 20
% trusses. The two forbidding conditions need only comparisons with single bounds, which ground
% linearly (evidence.lp tests each bound on its own); prediction.lp then computes the ranges of
% the hypotheses, whose matching is a fact.

#include "geometry.lp".
#include "matching.lp".
#include "evidence.lp".

#defined radial_range/3.
#defined tomato_range/3.
#defined tomatoes/2.
#defined tomato_tolerance/1.
#defined harvestable/1.
#defined open_slot/1.

% --- Candidates (no choice involved: all of this is computed while grounding) ---------------

% Heights at which a detection can be T: T's window, narrowed so that every other truss T2 keeps
% room in its own window. (Outside it T2 could neither be matched, as the relation to the
% detection would fail, nor be missing, as its predicted range would be empty.) With the relations
% below in force, this is the only way a predicted range can be empty, so no other test is needed.
span(T, Lo, Hi) :- window(T, _, _),
    Lo = #max { W : window(T, W, _) ; W - U, T2 : reach(T, T2, _, U), window(T2, W, _) },
    Hi = #min { W : window(T, _, W) ; W - L, T2 : reach(T, T2, L, _), window(T2, _, W) }.

off_axis(D, T) :- detection(D, _, R), radial_range(T, Lo, _), tol(Tol), R < Lo - Tol.
off_axis(D, T) :- detection(D, _, R), radial_range(T, _, Hi), tol(Tol), R > Hi + Tol.

ttol(K) :- K = #max { X : tomato_tolerance(X) ; 0 }.
crowded(D, T) :- tomatoes(D, N), tomato_range(T, _, Hi), ttol(K), N > Hi + K.

cand(D, T) :-
    detection(D, Z, _), span(T, Lo, Hi), Lo <= Z, Z <= Hi, not off_axis(D, T), not crowded(D, T).

% --- Relations between two matched detections ----------------------------------------------
% D1 as T1 and D2 as T2 (T1 below T2) need z(D2) - z(D1) >= L for every below(T1, T2, L) and
% z(D2) - z(D1) <= U for every above(T1, T2, U): the relation of linked trusses, or, for trusses
% without a chain of spacings between them, their order.
below(T1, T2, Lo - Tol) :- linked(T1, T2), reach(T1, T2, Lo, _), tol(Tol).
above(T1, T2, Hi + Tol) :- linked(T1, T2), reach(T1, T2, _, Hi), tol(Tol).
below(T1, T2, -Tol) :- truss(T1, R1), truss(T2, R2), R1 < R2, not linked(T1, T2), tol(Tol).

% Stated for every pair of candidates, these checks would ground one constraint per pair that
% breaks them (100k at 50 trusses / 60 detections). They ground instead through height buckets
% of `bucket` mm (an order encoding): each candidate D1 of T1 forbids, per relation to T2, the
% buckets of T2's candidates wholly beyond its bound with one constraint, and compares heights
% one by one only in the bucket the bound falls into. Any width gives the same answer sets: it
% trades the atoms of the order (one per bucket a truss's candidates span) against the
% comparisons in a bucket. (Z / W truncates, which keeps the buckets in height order.)
#const bucket = 64.
at(D, T, Z, Z / bucket) :- cand(D, T), detection(D, Z, _).
buckets(T, Lo, Hi) :- cand(_, T),
    Lo = #min { B : at(_, T, _, B) }, Hi = #max { B : at(_, T, _, B) }.
from(T, B) :- assign(D, T), at(D, T, _, B).          % T's detection lies in bucket B or higher
from(T, B) :- from(T, B + 1), buckets(T, Lo, _), B >= Lo.
upto(T, B) :- assign(D, T), at(D, T, _, B).          % ... in bucket B or lower
upto(T, B) :- upto(T, B - 1), buckets(T, _, Hi), B <= Hi.

% z(D2) < z(D1) + L: in a bucket below the bound's (all of T2's candidates when the bound lies
% above their buckets), or in the bound's bucket and lower.
:- assign(D1, T1), at(D1, T1, Z1, _), below(T1, T2, L), upto(T2, (Z1 + L) / bucket - 1).
:- assign(D1, T1), at(D1, T1, Z1, _), below(T1, T2, L), buckets(T2, _, Hi),
   (Z1 + L) / bucket - 1 > Hi, upto(T2, Hi).
:- assign(D1, T1), at(D1, T1, Z1, _), below(T1, T2, L),
   assign(D2, T2), at(D2, T2, Z2, (Z1 + L) / bucket), Z2 < Z1 + L.
% z(D2) > z(D1) + U: likewise above.
:- assign(D1, T1), at(D1, T1, Z1, _), above(T1, T2, U), from(T2, (Z1 + U) / bucket + 1).
:- assign(D1, T1), at(D1, T1, Z1, _), above(T1, T2, U), buckets(T2, Lo, _),
   (Z1 + U) / bucket + 1 < Lo, from(T2, Lo).
:- assign(D1, T1), at(D1, T1, Z1, _), above(T1, T2, U),
   assign(D2, T2), at(D2, T2, Z2, (Z1 + U) / bucket), Z2 > Z1 + U.

% --- The matching --------------------------------------------------------------------------

{ assign(D, T) : cand(D, T) } 1 :- detection(D, _, _).
:- truss(T, _), 2 { assign(D, T) : cand(D, T) }.

matched(D) :- assign(D, _).
outlier(D) :- detection(D, _, _), not matched(D).

% --- Negative evidence -----------------------------------------------------------------------
% The predicted range of missing T is its window cut by the range each matched detection implies
% for T (matching.lp: range_lo/range_hi); it may not lie inside a region seen empty (evidence.lp).

hypothesis(matching, matching).
assoc(matching, D, T) :- assign(D, T).
% Only a truss whose window meets an evident empty region can have its predicted range inside it.
ranged(matching, T) :- window(T, Lo, Hi), evident(_, ELo, EHi), Lo <= EHi, ELo <= Hi.

:- missing(matching, T), window(T, _, _), inside((matching, T), E), evident(E, _, _),
   not may_be_empty(T).
may_be_empty(T) :- harvestable(T).
may_be_empty(T) :- open_slot(T), not filled_above(T).
filled_above(T) :- open_slot(T), truss(T, R), assign(_, T2), open_slot(T2), truss(T2, R2), R2 > R.

#minimize { 1, D : outlier(D) }.

#show assign/2.
#show outlier/1.
