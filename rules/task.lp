% task.lp - Algorithm 1 of Senden et al.: is the task done, or can it go on?
%
% The task: localise every model truss below the leaf-removal level. It is done when one
% hypothesis is concluded (the only possible one of its family) and associates a detection with
% every required truss, and no detection or evidence waits to be matched (update.lp).
%
%   clingo task.lp FACTS.lp
%
% Input
%   required(T)               model truss T lies below the leaf-removal level.
%   concluded(H)              optional: H is the only possible hypothesis of its family.
%   assoc(H, D, T)            optional: under H, detection D is model truss T.
%   associate                 optional: the detections must be matched again first (update.lp).
%   cut_short(R)              optional: the current family is incomplete, cut short by bound R
%                             (hypotheses.lp).
%   unconfirmed(H, T)         optional: H localises required truss T only by a weak detection
%                             that no look checked yet (quality.lp): not done with T.
%   skill_left                optional: a skill is planned (skill_plan.lp).
%   harvested(H, T)           optional: under H, required truss T was harvested (hypotheses.lp):
%                             it is no longer required.
%   unfilled(H, T)            optional: under H, required slot T holds no new truss
%                             (hypotheses.lp): it is no longer required either.
%
% Output
%   done_with(H)              concluded H associates every required truss.
%   done                      the task is done.
%   continue                  not done, and there is something to do: associate or run a skill.
%   undetermined              not done, and nothing left to do: the episode ends without a
%                             conclusion.
%   undetermined(Why)         why: cut_short(R) (a bound cut the association short; nothing
%                             else is done then), no_consistent (no hypothesis fits the
%                             evidence), or no_skill_left (hypotheses remain, no look is left).
%
% done does not depend on skill_left, so skill_plan.lp may test "not done" (see decide.lp).

#defined concluded/1.
#defined assoc/3.
#defined associate/0.
#defined skill_left/0.
#defined cut_short/1.
#defined no_consistent/1.
#defined current/1.
#defined unconfirmed/2.
#defined harvested/2.
#defined unfilled/2.

covers(H, T) :- assoc(H, _, T).
covers(H, T) :- harvested(H, T).
covers(H, T) :- unfilled(H, T).
lacks(H) :- concluded(H), required(T), not covers(H, T).
lacks(H) :- concluded(H), unconfirmed(H, _).
stopped :- cut_short(_).
done_with(H) :- concluded(H), not lacks(H), not associate, not stopped.
done :- done_with(_).

continue :- not done, not stopped, associate.
continue :- not done, not stopped, skill_left.
undetermined :- not done, not continue.

undetermined(cut_short(R)) :- undetermined, cut_short(R).
undetermined(no_consistent) :- undetermined, not stopped, current(F), no_consistent(F).
undetermined(no_skill_left) :- undetermined, not stopped, not undetermined(no_consistent).

#show done/0.
#show done_with/1.
#show continue/0.
#show undetermined/0.
#show undetermined/1.
