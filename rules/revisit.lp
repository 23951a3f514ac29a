% revisit.lp - a plant seen again: where its known trusses can be now, and what changed.
%
% Two questions about the instance graph of a plant (what an earlier visit concluded it has),
% each asked with its own facts (one answer set):
%   windows:  where the next visit looks for each known truss, and for a new one above them;
%   changes:  what a concluded visit changed against the revision before it.
%
%   clingo revisit.lp FACTS.lp
%
% All lengths are integers in millimetres (lowering in millimetres per day); identifiers may be
% constants (t1) or strings (IRIs).
%
% Input (windows)
%   known(T, Z)               the current revision knows truss T, measured Z above the stem base.
%   known_radial(T, R)        optional: and R from the stem axis.
%   known_tomatoes(T, N)      optional: the detection it was measured by held N tomatoes.
%   fewest(M)                 optional: the fewest tomatoes a truss of the model carries.
%   tolerance(Tol)            optional, default 0: the association's measurement tolerance,
%                             which widens every range it is given.
%   days(N)                   whole days since that visit (rounded up).
%   lowering(Lo, Hi)          the plant model's lowering per day (tom:loweringPerDayMin/Max).
%   slack(S)                  how far a measured centre may be off (a truss seen partly).
%   model_spacing(Lo, Hi)     a spacing of the plant model between neighbouring trusses.
%   slot(S, K)                the IRI the K-th new truss would get (K = 1, 2, ...: the lowest
%                             above the top known truss first), for K up to more than the
%                             setting rate allows (days + 1: the shapes bound the rate to 1).
%   setting(R)                optional: the most trusses the plant model sets per 1000 days
%                             (tom:trussesSetPerDayMax); without it, one slot.
%
% Output (windows)
%   instance_truss(T, Rank, Lo, Hi)   T is a truss of the plant now, Rank 1 the lowest, its
%                             centre at heights [Lo, Hi]: its last height lowered by N days of
%                             lowering, +- the slack. The K-th open slot gets the K-th rank
%                             above the top, K times the model's spacing above the top known
%                             truss, lowered alike.
%   instance_spacing(T1, T2, Lo, Hi)  T2 is the next truss above T1: known neighbours keep the
%                             gap they were measured at (+- the slack) - a lowering moves every
%                             truss by one shared offset, not each on its own, so a detection
%                             off by more (a truss seen in part, its centre towards the part
%                             seen) is no localisation of that truss, and the task looks for it
%                             again; the first open slot lies the model's spacing above the top,
%                             each next one the model's spacing above the one before.
%   instance_radial(T, Lo, Hi)  known T's centre lies [Lo, Hi] from the stem axis: where it was
%                             measured, +- the slack less the tolerance (which the association
%                             adds again: in all, the slack); +- twice the slack if it was
%                             measured in part (fewer tomatoes than a truss carries: that centre
%                             may be off by the slack too). A lowering moves a truss down, not away
%                             from the stem, so a detection farther off (a truss seen in part
%                             beside a leaf, its centre towards the part seen) is no
%                             localisation of that truss, and the task looks for it again.
%   harvestable(T)            known truss T may be gone: a look that could see it and saw
%                             nothing in its window says harvested (hypotheses.lp).
%   instance_required(T)      the task must localise known truss T (or find it harvested), and
%                             fill open slot T (or see it unfilled, hypotheses.lp): a new truss
%                             hidden by a leaf is looked for, not missed.
%   open_slot(S)              S may hold a new truss: a truss sets every 1 / rate days at most, so
%                             in N days at most floor(N * rate) + 1 of them (the first may have
%                             set just after the last visit). The region scan covers its window
%                             too, and checks it to be seen clear (skills/scan.py).
%
% Input (changes)
%   known(T, Z)               as above: the revision before.
%   measured(T, Z)            the concluded visit localised truss T at height Z.
%   slack(S)                  as above.
%   open_slot(S)              optional: the visit looked for a new truss S (as output above).
%
% Output (changes)
%   harvested(T)              known T is not in the conclusion (it concluded T harvested).
%   appeared(T)               T is in the conclusion and was not known: a new truss.
%   no_new_truss(S)           open slot S is not in the conclusion (it concluded S unfilled): no
%                             new truss set there - a finding, not a harvest.
%   lowered(D)                the plant was lowered by D: the mean of the known trusses' moves.
%   strays(T)                 T moved by more than twice the slack from that shared offset: the
%                             visit is no coherent revision of the one before.

#defined known/2.
#defined known_radial/2.
#defined tolerance/1.
#defined known_tomatoes/2.
#defined fewest/1.
#defined days/1.
#defined lowering/2.
#defined slack/1.
#defined model_spacing/2.
#defined slot/2.
#defined setting/1.
#defined open_slot/1.
#defined measured/2.

% --- windows ---------------------------------------------------------------------------------

rank(T, R + 1) :- known(T, Z), R = #count { T2 : known(T2, Z2), Z2 < Z }.
top(T, Z) :- known(T, Z), not known_above(T).
known_above(T) :- known(T, Z), known(_, Z2), Z2 > Z.
next_up(T1, T2) :- rank(T1, R), rank(T2, R + 1).

drift(N * Lo, N * Hi) :- days(N), lowering(Lo, Hi).
sp(Lo, Hi) :- Lo = #min { L : model_spacing(L, _) }, Hi = #max { H : model_spacing(_, H) },
    model_spacing(_, _).

instance_truss(T, R, Z - D - S, Z - C + S) :- known(T, Z), rank(T, R), drift(C, D), slack(S).
slots(N * R / 1000 + 1) :- days(N), setting(R).
slots(1) :- days(_), not setting(_).
open_slot(New) :- slot(New, K), slots(M), K <= M, top(_, _), sp(_, _).
instance_truss(New, R + K, Z + K * L - D - S, Z + K * H - C + S) :-
    open_slot(New), slot(New, K), top(T, Z), rank(T, R), sp(L, H), drift(C, D), slack(S).

instance_spacing(T1, T2, Z2 - Z1 - S, Z2 - Z1 + S) :-
    next_up(T1, T2), known(T1, Z1), known(T2, Z2), slack(S).
instance_spacing(T, New, L, H) :- open_slot(New), slot(New, 1), top(T, _), sp(L, H).
instance_spacing(Below, New, L, H) :-
    open_slot(New), slot(New, K), slot(Below, K - 1), open_slot(Below), sp(L, H).

tol(X) :- X = #max { T : tolerance(T) ; 0 }.
in_part(T) :- known_tomatoes(T, N), fewest(M), N < M.
radial_slack(T, S) :- known_radial(T, _), slack(S), not in_part(T).
radial_slack(T, 2 * S) :- known_radial(T, _), slack(S), in_part(T).
instance_radial(T, R - W + X, R + W - X) :- known_radial(T, R), radial_slack(T, W), tol(X).

harvestable(T) :- known(T, _).
instance_required(T) :- known(T, _).
instance_required(S) :- open_slot(S).

% --- changes ---------------------------------------------------------------------------------

seen(T) :- measured(T, _).
harvested(T) :- known(T, _), not seen(T).
appeared(T) :- measured(T, _), not known(T, _).
no_new_truss(S) :- open_slot(S), not seen(S).
move(T, Z0 - Z) :- known(T, Z0), measured(T, Z).
lowered(S / N) :- S = #sum { M, T : move(T, M) }, N = #count { T : move(T, _) }, N > 0.
strays(T) :- move(T, M), lowered(D), slack(S), M - D > 2 * S.
strays(T) :- move(T, M), lowered(D), slack(S), D - M > 2 * S.

#show instance_truss/4.
#show instance_spacing/4.
#show instance_radial/3.
#show harvestable/1.
#show instance_required/1.
#show open_slot/1.
#show harvested/1.
#show appeared/1.
#show no_new_truss/1.
#show lowered/1.
#show strays/1.
