% decide.lp - one decision of the query machine: hypotheses, whether to match again, the task,
% whether what is matched is localised well enough, and the skill plan (Algorithm 2, or the
% information-gain choice of test_selection.lp).
%
%   clingo decide.lp FACTS.lp
%
% Input and output: those of its parts. Deterministic: one answer set. The query machine
% acts on it in this order: record refuted/3; if associate, match the detections again; if done,
% conclude done_with/1; if undetermined, stop; else run next/1 or next/3 at its target/4 (from the
% viewpoint set views/1 when test_selection.lp chose it, else from all the skill's viewpoints).
%
% The parts compose without a loop through negation: update.lp derives associate from facts and
% no_consistent/1 only; task.lp derives done from concluded/1, assoc/3 and associate, never from
% skill_left; skill_plan.lp plans only when "not done" and "not associate"; then task.lp reads
% skill_left to tell continue from undetermined. Strata: hypotheses -> associate -> done -> plan
% -> skill_left -> continue / undetermined. Keep it so: a rule that derives done (or
% concluded) from plan/skill_left would make the decision depend on itself.

#include "hypotheses.lp".
#include "update.lp".
#include "quality.lp".
#include "task.lp".
#include "skill_plan.lp".
#include "test_selection.lp".
