% reobservation.lp - which new truss detections are a truss seen again.
%
% A skill execution clusters only its own images, so a truss that an earlier execution detected
% is detected again when a later one sees it. Such a detection is kept (marked as re-observing
% the earlier one) but not matched to the model a second time. It re-observes the closest earlier
% detection that is near enough and of a similar size: a cluster of two merged trusses is not
% the same object as one of them seen alone. Only a detection that the current hypotheses match
% to a truss can be seen again: one that every matching leaves out (two trusses merged, a partial
% cluster off its truss) stands for no truss, and a detection near it is one of its own.
%
% A look aimed at confirming a weak detection K (one with fewer tomatoes than the model's trusses
% carry: quality.lp) that sees a cluster as big or bigger near K has seen the truss better (the
% look is centred on K, from other viewpoints than found it): that detection
% supersedes K, which is then left out of the matching (and of the reports), never deleted.
%
%   clingo reobservation.lp FACTS.lp
%
% Input (lengths in millimetres, robot frame)
%   known(K, X, Y, Z, N)      an earlier detection K of the task (not itself a re-observation):
%                             its centre and its number of tomatoes.
%   new(D, X, Y, Z, N)        a detection D of the execution being written.
%   reobserve_radius(R)       a new detection closer than R to an earlier one may re-observe it.
%   confirming(K)             optional: the execution is a look aimed at confirming detection K.
%   remeasuring(K)            optional: and K is not weak but disputed (quality.lp): hypotheses
%                             disagree on it, and the look measures it from another side.
%   matched(K)                optional: a hypothesis of the current family matches K to a truss
%                             (without a family yet, every earlier detection counts as matched).
%
% Output
%   same_size(D, K)           D and K differ by at most size_slack tomatoes, or by at most
%                             size_share percent of the larger count.
%   supersedes(D, K)          D is K seen better: of the new detections closer than
%                             confirm_reach * R to a K being confirmed (a part of a truss has
%                             its centre off the truss's) and with as many tomatoes as K or more,
%                             or, for a K being remeasured, of those K is near and of its size,
%                             the closest (ties: the first by name).
%   reobserves(D, K)          D is K seen again: of the matched earlier detections closer than R
%                             and of the same size, the closest (ties: the first by name); never
%                             a D that supersedes.

#const size_slack = 3.
#const size_share = 35.
#const confirm_reach = 2.   % a weak detection's centre is off its truss: look R times this far

#defined known/5.
#defined new/5.
#defined confirming/1.
#defined remeasuring/1.
#defined matched/1.

any_matched :- matched(_).
standing(K) :- known(K, _, _, _, _), matched(K).
standing(K) :- known(K, _, _, _, _), not any_matched.

same_size(D, K) :- new(D, _, _, _, N1), known(K, _, _, _, N2), |N1 - N2| <= size_slack.
same_size(D, K) :-
    new(D, _, _, _, N1), known(K, _, _, _, N2), 200 * |N1 - N2| <= size_share * (N1 + N2 + |N1 - N2|).

near(D, K, S) :-
    new(D, X1, Y1, Z1, _), known(K, X2, Y2, Z2, _), reobserve_radius(R), standing(K),
    S = (X1 - X2) ** 2 + (Y1 - Y2) ** 2 + (Z1 - Z2) ** 2, S < R ** 2, same_size(D, K).
farther(D, K) :- near(D, K, S), near(D, K2, S2), (S2, K2) < (S, K).
better(D, K, S) :-
    new(D, X1, Y1, Z1, N1), known(K, X2, Y2, Z2, N2), confirming(K), reobserve_radius(R),
    S = (X1 - X2) ** 2 + (Y1 - Y2) ** 2 + (Z1 - Z2) ** 2, S < (confirm_reach * R) ** 2, N1 >= N2.
% a disputed K measured again from elsewhere: the same truss, its new measurement stands
better(D, K, S) :- near(D, K, S), remeasuring(K).
not_best(D, K) :- better(D, K, S), better(D2, K, S2), (S2, D2) < (S, D).
supersedes(D, K) :- better(D, K, _), not not_best(D, K).
superseding(D) :- supersedes(D, _).

reobserves(D, K) :- near(D, K, _), not farther(D, K), not superseding(D).

#show reobserves/2.
#show supersedes/2.
