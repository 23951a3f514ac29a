% hypotheses.lp - exclusivity, refutation and conclusion of the hypotheses of each family.
%
% A family is the set of alternative hypotheses from one association: exactly one of them is
% true. Each answer set is one candidate world, true(H) naming its true hypothesis per family;
% refuted/possible/alternative/concluded/no_consistent are the same in every answer set.
%
%   clingo hypotheses.lp FACTS.lp 0
%
% Input (all optional: with no hypotheses yet there is one empty answer set)
%   hypothesis(H, F)          hypothesis H belongs to family F.
%   assoc(H, D, T)            under H, detection D is model truss T (not needed here).
%   missing(H, T)             H associates no detection with model truss T.
%   predicted(H, T, Lo, Hi)   under H, missing T lies at heights [Lo, Hi] (prediction.lp).
%   empty(E, Lo, Hi)          a targeted look E saw no truss at heights [Lo, Hi].
%
% Output
%   refuted(H, E, T)          H is refuted because it leaves T missing and predicts T inside
%                             the empty region E.
%   refuted(H)                H is refuted for some reason.
%   possible(H)               H is not refuted.
%   alternative(H1, H2)       H1 and H2 are different hypotheses of one family.
%   concluded(H)              H is the only possible hypothesis of its family.
%   no_consistent(F)          no hypothesis of family F is possible.
%   true(H)                   in this answer set, H is the true hypothesis of its family.

#defined hypothesis/2.
#defined assoc/3.
#defined missing/2.
#defined predicted/4.
#defined empty/3.

refuted(H, E, T) :-
    missing(H, T), predicted(H, T, Lo, Hi), empty(E, ELo, EHi), ELo <= Lo, Hi <= EHi.
refuted(H) :- refuted(H, _, _).
possible(H) :- hypothesis(H, _), not refuted(H).

alternative(H1, H2) :- hypothesis(H1, F), hypothesis(H2, F), H1 != H2.

family(F) :- hypothesis(_, F).
possible_count(F, N) :- family(F), N = #count { H : possible(H), hypothesis(H, F) }.
concluded(H) :- possible(H), hypothesis(H, F), possible_count(F, 1).
no_consistent(F) :- possible_count(F, 0).

% Exclusivity: exactly one possible hypothesis of each family is true.
1 { true(H) : possible(H), hypothesis(H, F) } 1 :- family(F), not no_consistent(F).

#show refuted/3.
#show refuted/1.
#show possible/1.
#show alternative/2.
#show concluded/1.
#show no_consistent/1.
#show true/1.
