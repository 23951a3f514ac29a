% quality.lp - which matched detections are too weak to count as localised.
%
% A truss detection carries its quality: the tomatoes it was clustered from, against the tomatoes
% the model says a truss carries. A cluster of fewer is a truss seen only in part (a leaf or a
% neighbour hides the rest, or it lies at the edge of the images), and its centre is off towards
% the part that was seen. One tomato short (hidden_slack) is still a whole truss: from any one
% side a tomato may hide behind the others. (Measured on the shipped situations: with no slack,
% the confirming looks cost a quarter more viewpoints for one false conclusion fewer in 260 tests.) With the information-gain planner, a required truss that a hypothesis
% matches only to such a weak detection is not yet localised: the task is not done with it, and a
% look that confirms it is a test like any other (test_selection.lp). Once a look was aimed at it
% again (whatever it saw) the detection counts as checked: a better cluster there supersedes it
% (reobservation.lp), else it stands as the best there is. The paper's planner (planner(paper),
% or none) takes every detection as it is, as Algorithm 1 does.
%
%   clingo quality.lp FACTS.lp        (decide.lp includes it)
%
% Input (lengths in millimetres, plant frame)
%   planner(P)                the planner; weakness matters with planner(infogain) only.
%   assoc(H, D, T), possible(H), required(T), missing(H, T): as in hypotheses.lp and
%                             skill_plan.lp.
%   tomatoes(D, N)            detection D was clustered from N tomatoes.
%   tomato_min(T, M)          model truss T carries at least M tomatoes.
%   detection_z(D, Z)         the height of D above the stem base.
%   looked(R, Lo, Hi)         a targeted look was aimed at heights [Lo, Hi] (region R).
%   region_of(R, E)           region R is of the look of skill execution E.
%   found_in(D, E)            detection D was made by skill execution E.
%   confirm_look(E)           execution E was a look aimed at confirming a weak detection.
%   aimed_at(D, E)            the look of execution E was aimed at confirming detection D.
%   reobserve_radius(Rad)     how near a look's aim must be to count as aimed at D.
%
% Output
%   weak(D)                   a possible hypothesis matches D to a truss that carries more
%                             tomatoes than D holds, by more than hidden_slack.
%   disputed(D)               complete matchings (possible hypotheses that leave no required
%                             truss missing) disagree on D: one matches it to a truss, another
%                             leaves it out (e.g. one of them takes a neighbour's truss inside
%                             the radial range for the plant's).
%   confirmable(D)            D is weak or disputed: a look that confirms it is a test
%                             (test_selection.lp).
%   checked(D)                confirmable D was looked at again (disputed D: by a look aimed
%                             at it): a later look was aimed within the radius
%                             of it, or D itself came from a look that confirmed another (the
%                             look that found D does not count: from the other side, or closer,
%                             the truss may show whole).
%   unconfirmed(H, T)         H localises required truss T only by a weak, unchecked detection.

#const hidden_slack = 1.   % tomatoes of a whole truss that one view may not see: hidden behind others

#defined planner/1.
#defined assoc/3.
#defined missing/2.
#defined possible/1.
#defined required/1.
#defined tomatoes/2.
#defined tomato_min/2.
#defined detection_z/2.
#defined looked/3.
#defined reobserve_radius/1.
#defined region_of/2.
#defined found_in/2.
#defined confirm_look/1.
#defined aimed_at/2.

weak(D) :-
    planner(infogain), assoc(H, D, T), possible(H), tomatoes(D, N), tomato_min(T, M),
    N < M - hidden_slack.
% two complete matchings that disagree on D (one matches it, another leaves it out): measured
% again, from elsewhere, D may fit one of them no longer. (Where a truss is missing, a look for
% it tells the matchings apart, and a detection that one leaves out is a part or a merge.)
disputed(D) :-
    planner(infogain), assoc(H, D, _), complete(H), complete(H2), not matches(H2, D).
matches(H, D) :- assoc(H, D, _).
complete(H) :- possible(H), not leaves_missing(H).
leaves_missing(H) :- missing(H, T), required(T).
confirmable(D) :- weak(D).
confirmable(D) :- disputed(D).
checked(D) :-
    weak(D), detection_z(D, Z), looked(G, Lo, Hi), reobserve_radius(R), Lo - R <= Z, Z <= Hi + R,
    region_of(G, E), not found_in(D, E).
% a disputed D beside another at its height: only a look aimed at it measured it again
checked(D) :- disputed(D), aimed_at(D, _).
checked(D) :- confirmable(D), found_in(D, E), confirm_look(E).
unconfirmed(H, T) :- assoc(H, D, T), possible(H), required(T), weak(D), not checked(D).

#show weak/1.
#show disputed/1.
#show checked/1.
#show unconfirmed/2.
