% skill_plan.lp - Algorithm 2 of Senden et al.: which skill to run next, where, and why.
%
% Skills are described by facts from the world model; this file never names a skill.
% With nothing associated yet, scan the region (skill A in the paper); otherwise look at each
% truss that a possible hypothesis leaves missing, at the heights it predicts there (skill B),
% unless a targeted look was already aimed at a range that contains that prediction.
%
%   clingo skill_plan.lp FACTS.lp
%
% Input
%   skill(S)                  S is a skill the robot has.
%   capability(S, C)          S performs a region_scan or a targeted_look.
%   executed(S)               optional: S was run at least once in this episode.
%   possible(H)               optional: hypothesis H is not refuted.
%   assoc(H, D, T)            optional: under H, detection D is model truss T.
%   missing(H, T)             optional: H associates no detection with model truss T.
%   predicted(H, T, Lo, Hi)   optional: under H, missing T lies at heights [Lo, Hi] (mm).
%   looked(E, Lo, Hi)         optional: a targeted look E was aimed at heights [Lo, Hi], whatever
%                             it found (a truss, nothing, or an unreachable viewpoint).
%   required(T)               model truss T lies below the leaf-removal level; only these are
%                             looked for.
%   done                      optional: the task is done (task.lp); then nothing is planned.
%
% Output
%   plan(S)                   run region-scan skill S.
%   plan(S, H, T)             run targeted-look skill S for missing truss T of hypothesis H.
%   target(H, T, Lo, Hi)      the heights such a look is aimed at.
%   skill_left                some plan exists.

#defined executed/1.
#defined possible/1.
#defined assoc/3.
#defined missing/2.
#defined predicted/4.
#defined looked/3.
#defined done/0.

associated :- assoc(_, _, _).
scanned :- executed(S), capability(S, region_scan).

plan(S) :- skill(S), capability(S, region_scan), not associated, not scanned, not done.

looked_at(H, T) :- predicted(H, T, Lo, Hi), looked(_, ELo, EHi), ELo <= Lo, Hi <= EHi.

plan(S, H, T) :-
    skill(S), capability(S, targeted_look), possible(H), missing(H, T), required(T),
    predicted(H, T, _, _), not looked_at(H, T), not done.

target(H, T, Lo, Hi) :- plan(_, H, T), predicted(H, T, Lo, Hi).

skill_left :- plan(_).
skill_left :- plan(_, _, _).

#show plan/1.
#show plan/3.
#show target/4.
#show skill_left/0.
