% update.lp - when the detections must be matched to the model again (a new family).
%
% The hypotheses of the current family were matched from the detections and the negative
% evidence they were derived from. They are matched again when something they did not use could
% change them: a detection they have not seen, or, once none of them survives, negative evidence
% they were not matched with. The first association follows the first skill execution.
%
%   clingo update.lp FACTS.lp
%
% Input
%   executed(S)               optional: skill S was run at least once in this task.
%   current(F)                optional: F is the task's current family (the newest, which no
%                             other family revises).
%   used(F, X)                optional: family F was derived from X (a detection or a region).
%   detected(D)               optional: D is a truss detection of the task (re-observations of
%                             an earlier detection are not: reobservation.lp).
%   empty(E, Lo, Hi)          optional: a targeted look E saw no truss at heights [Lo, Hi].
%   no_consistent(F)          optional: no hypothesis of family F is possible (hypotheses.lp).
%   cut_short(R)              optional: the current family is incomplete (hypotheses.lp): it is
%                             not matched again (the task ends undetermined instead).
%
% Output
%   associate(first)          a skill ran and nothing was matched yet.
%   associate(new_detection)  a detection the current family did not use.
%   associate(new_evidence)   the current family has no consistent hypothesis, and an empty
%                             region it was not matched with may give one.
%   associate                 some associate/1 holds: match again before deciding anything else.

#defined executed/1.
#defined current/1.
#defined used/2.
#defined detected/1.
#defined empty/3.
#defined no_consistent/1.
#defined cut_short/1.

matched_before :- current(_).
associate(first) :- executed(_), not matched_before.
associate(new_detection) :- detected(D), current(F), not used(F, D).
associate(new_evidence) :- no_consistent(F), current(F), empty(E, _, _), not used(F, E).
associate :- associate(_), not cut_short(_).

#show associate/1.
#show associate/0.
