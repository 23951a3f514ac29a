% skill_plan.lp - Algorithm 2 of Senden et al.: which skill to run next, where, and why.
%
% Skills are described by facts from the world model; this file never names a skill.
% With nothing associated yet, scan the region (skill A in the paper); otherwise look at each
% truss that a possible hypothesis leaves missing, at the heights it predicts there (skill B),
% unless a targeted look was already aimed at a range that contains that prediction. Of all that
% is planned, one runs now: the region scan first, then the look at the lowest missing truss.
%
%   clingo skill_plan.lp FACTS.lp
%
% Input
%   skill(S)                  S is a skill the robot has.
%   capability(S, C)          S performs a region_scan or a targeted_look.
%   truss(T, Rank)            model truss T; Rank 1 is the lowest on the stem.
%   executed(S)               optional: S was run at least once in this episode.
%   possible(H)               optional: hypothesis H is not refuted.
%   assoc(H, D, T)            optional: under H, detection D is model truss T.
%   missing(H, T)             optional: H associates no detection with model truss T.
%   predicted(H, T, Lo, Hi)   optional: under H, missing T lies at heights [Lo, Hi].
%   looked_at(H, T)           optional: a targeted look already covered the range H predicts
%                             for T, whatever it found (hypotheses.lp).
%   required(T)               model truss T lies below the leaf-removal level; only these are
%                             looked for.
%   done                      optional: the task is done (task.lp); then nothing is planned.
%   associate                 optional: the detections must be matched again first (update.lp);
%                             then nothing is planned either.
%   cut_short(R)              optional: the current family is incomplete (hypotheses.lp): no
%                             look can make a conclusion from it, so none is planned.
%   harvestable(T)            optional: T is a known truss of a revisited plant (revisit.lp).
%   planner(P)                optional: with planner(infogain) and in_table (test_selection.lp)
%                             the look to run is chosen there, by information gain per cost; else
%                             (planner(paper), or none) here, as Algorithm 2 does.
%
% Output
%   plan(S)                   run region-scan skill S.
%   plan(S, H, T)             run targeted-look skill S for missing truss T of hypothesis H.
%   target(H, T, Lo, Hi)      the heights such a look is aimed at.
%   next(S)                   the skill to run now: a planned region scan (the first by name).
%   next(S, H, T)             or, with no scan planned, the planned look at the lowest missing
%                             truss (by rank; ties: the first hypothesis, then skill, by name).
%   skill_left                some plan exists (a look: only when this file chooses the look).
%   one_side(H, T)            the look next/3 chose, at a known truss T of a revisited plant
%                             (paper planner), is made from one side, one it was not looked at
%                             from yet (looked_from/3: the query machine picks the first such
%                             side the look offers): measured over the shipped revisits, every
%                             look that found a known truss found it from either side alone; one
%                             that sees nothing from one side is no evidence alone, and the
%                             other side is looked from next (the task then has both).
%   scan_windows              a region scan covers only the trusses' height windows, not the
%                             whole region: the information-gain planner's knowledge-driven scan,
%                             and on a revisited plant, whose trusses' windows are narrow.

#defined executed/1.
#defined looked_at/2.
#defined predicted/4.
#defined possible/1.
#defined assoc/3.
#defined missing/2.
#defined done/0.
#defined associate/0.
#defined cut_short/1.
#defined planner/1.
#defined in_table/0.
#defined harvestable/1.

associated :- assoc(_, _, _).
scanned :- executed(S), capability(S, region_scan).
waiting :- done.
waiting :- associate.
waiting :- cut_short(_).

plan(S) :- skill(S), capability(S, region_scan), not associated, not scanned, not waiting.

plan(S, H, T) :-
    skill(S), capability(S, targeted_look), possible(H), missing(H, T), required(T),
    predicted(H, T, _, _), not looked_at(H, T), not waiting.

target(H, T, Lo, Hi) :- plan(_, H, T), predicted(H, T, Lo, Hi).

scan_windows :- planner(infogain).
scan_windows :- harvestable(_).

by_gain :- planner(infogain), in_table.
skill_left :- plan(_).
skill_left :- plan(_, _, _), not by_gain.

scan_later(S) :- plan(S), plan(S2), S2 < S.
next(S) :- plan(S), not scan_later(S).
look_later(S, H, T) :-
    plan(S, H, T), truss(T, R), plan(S2, H2, T2), truss(T2, R2), (R2, H2, S2) < (R, H, S).
next(S, H, T) :- plan(S, H, T), not look_later(S, H, T), not plan(_), not by_gain.
one_side(H, T) :- next(_, H, T), harvestable(T), not by_gain.

#show plan/1.
#show plan/3.
#show target/4.
#show next/1.
#show next/3.
#show skill_left/0.
#show scan_windows/0.
#show one_side/2.
