% decide.lp - one decision of the query machine: hypotheses, then task, then skill plan.
%
%   clingo decide.lp FACTS.lp 1
%
% Input and output: those of the three parts. One answer set per candidate world (true/1 of
% hypotheses.lp); every other output is the same in all of them, so one answer set suffices.
%
% The parts compose without a loop through negation: task.lp derives done from concluded/1 and
% assoc/3 only, never from skill_left; skill_plan.lp plans only when "not done"; then task.lp
% reads skill_left to tell continue from undetermined. Strata: hypotheses -> done -> plan ->
% skill_left -> continue / undetermined. Keep it so: a rule that derives done (or concluded)
% from plan/skill_left would make the decision depend on itself.

#include "hypotheses.lp".
#include "task.lp".
#include "skill_plan.lp".
