% hypotheses.lp - exclusivity, refutation and conclusion of the hypotheses of each family, and
% which of their predictions a look has already covered.
%
% A family is the set of alternative hypotheses from one association: they exclude each other and
% exactly one of them is true. So a hypothesis is concluded when every other hypothesis of its
% family is refuted, and a family none of whose hypotheses survives has no consistent hypothesis.
% Deterministic: one answer set.
%
%   clingo hypotheses.lp FACTS.lp
%
% Input (all optional: with no hypotheses nothing is derived)
%   truss(T, Rank)            model truss T (matching.lp: what a hypothesis leaves missing).
%   current(F)                F is the task's current family (it may hold no hypothesis at all,
%                             when no matching was consistent).
%   incomplete(F, R)          a bound R (hypothesis_bound, time_bound) cut the association of
%                             family F short: it may lack the true matching.
%   hypothesis(H, F)          hypothesis H belongs to family F.
%   assoc(H, D, T)            under H, detection D is model truss T.
%   predicted(H, T, Lo, Hi)   under H, missing T lies at heights [Lo, Hi] (prediction.lp).
%   looked(E, Lo, Hi)         a targeted look E covered heights [Lo, Hi], whatever it found.
%   empty(E, Lo, Hi)          a targeted look E saw no truss at heights [Lo, Hi].
%   view_set(E, V)            optional: the viewpoints of E's look (evidence.lp): a look from
%                             one side (side(D)) refutes and covers only together with a look
%                             from another side.
%   harvestable(T)            optional: T is a known truss of a revisited plant (revisit.lp):
%                             evidence that it is not where H predicts it says it was harvested.
%   open_slot(T)              optional: T is a slot a new truss may fill (revisit.lp): evidence
%                             that nothing is where H predicts it says no new truss set there.
%
% Output
%   refuted(H, E, T)          H is refuted because it leaves T missing and predicts T inside
%                             the region E seen empty (evidence.lp: inside/2, evident/3; for
%                             two one-sided looks, E is the second of them by azimuth).
%   harvested(H, T)           H leaves harvestable T missing and T's predicted range was seen
%                             empty (as refuted/3 would say for any other truss): under H, T is
%                             gone, and no longer required (task.lp).
%   unfilled(H, T)            likewise for open slot T: under H no new truss set there, and T
%                             is no longer required. A truss sets above the one below it, so an
%                             H that fills a slot above T is refuted instead (refuted/3).
%   possible(H)               H is not refuted.
%   looked_at(H, T)           a look covered the whole range H predicts for missing T (looking
%                             there again would tell nothing new): a look all around, or
%                             one-sided looks from two sides.
%   looked_from(H, T, V)      a look from viewpoint set V covered it (not to be repeated).
%   concluded(H)              H is the only possible hypothesis of a complete family.
%   no_consistent(F)          no hypothesis of family F is possible.
%   cut_short(R)              the current family is incomplete, cut short by bound R: nothing
%                             can be concluded from it (the task ends undetermined: task.lp).

#include "matching.lp".
#include "evidence.lp".

#defined current/1.
#defined truss/2.
#defined incomplete/2.
#defined harvestable/1.
#defined open_slot/1.

% H leaves T missing where region E (the second of two one-sided looks) was seen empty.
absent(H, T, E) :- missing(H, T), inside((H, T), E), evident(E, _, _), not paired(E).
absent(H, T, E2) :- missing(H, T), inside((H, T), both(E1, E2)), evident(both(E1, E2), _, _).
paired(both(E1, E2)) :- evident(both(E1, E2), _, _).
refuted(H, E, T) :- absent(H, T, E), not harvestable(T), not open_slot(T).
% A known truss of a revisited plant that is not there is harvested, not a refutation; a slot
% with nothing there holds no new truss - unless H fills a slot above it.
harvested(H, T) :- absent(H, T, _), harvestable(T).
filled_above(H, T) :- open_slot(T), truss(T, R), found(H, T2), open_slot(T2), truss(T2, R2),
    R2 > R.
unfilled(H, T) :- absent(H, T, _), open_slot(T), not filled_above(H, T).
refuted(H, E, T) :- absent(H, T, E), open_slot(T), filled_above(H, T).
refuted(H) :- refuted(H, _, _).
looked_at(H, T) :- missing(H, T), inside((H, T), E), looked(E, _, _), not one_sided(E).
looked_at(H, T) :-
    looked_from(H, T, side(A)), looked_from(H, T, side(B)), A < B.
looked_from(H, T, V) :- missing(H, T), inside((H, T), E), looked(E, _, _), view_set(E, V).
possible(H) :- hypothesis(H, _), not refuted(H).

family(F) :- hypothesis(_, F).
family(F) :- current(F).
possible_count(F, N) :- family(F), N = #count { H : possible(H), hypothesis(H, F) }.
concluded(H) :- possible(H), hypothesis(H, F), possible_count(F, 1), not incomplete(F, _).
no_consistent(F) :- possible_count(F, 0).
cut_short(R) :- current(F), incomplete(F, R).

#show refuted/3.
#show harvested/2.
#show unfilled/2.
#show possible/1.
#show looked_at/2.
#show looked_from/3.
#show concluded/1.
#show no_consistent/1.
#show cut_short/1.
