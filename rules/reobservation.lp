% reobservation.lp - which new truss detections are a truss seen again.
%
% A skill execution clusters only its own images, so a truss that an earlier execution detected
% is detected again when a later one sees it. Such a detection is kept (marked as re-observing
% the earlier one) but not matched to the model a second time. It re-observes the closest earlier
% detection that is near enough and of a similar size: a cluster of two merged trusses is not
% the same object as one of them seen alone.
%
%   clingo reobservation.lp FACTS.lp
%
% Input (lengths in millimetres, robot frame)
%   known(K, X, Y, Z, N)      an earlier detection K of the task (not itself a re-observation):
%                             its centre and its number of tomatoes.
%   new(D, X, Y, Z, N)        a detection D of the execution being written.
%   reobserve_radius(R)       a new detection closer than R to an earlier one may re-observe it.
%
% Output
%   same_size(D, K)           D and K differ by at most size_slack tomatoes, or by at most
%                             size_share percent of the larger count.
%   reobserves(D, K)          D is K seen again: of the earlier detections closer than R and of
%                             the same size, the closest (ties: the first by name).

#const size_slack = 3.
#const size_share = 35.

#defined known/5.
#defined new/5.

same_size(D, K) :- new(D, _, _, _, N1), known(K, _, _, _, N2), |N1 - N2| <= size_slack.
same_size(D, K) :-
    new(D, _, _, _, N1), known(K, _, _, _, N2), 200 * |N1 - N2| <= size_share * (N1 + N2 + |N1 - N2|).

near(D, K, S) :-
    new(D, X1, Y1, Z1, _), known(K, X2, Y2, Z2, _), reobserve_radius(R),
    S = (X1 - X2) ** 2 + (Y1 - Y2) ** 2 + (Z1 - Z2) ** 2, S < R ** 2, same_size(D, K).
farther(D, K) :- near(D, K, S), near(D, K2, S2), (S2, K2) < (S, K).
reobserves(D, K) :- near(D, K, _), not farther(D, K).

#show reobserves/2.
