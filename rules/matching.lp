% matching.lp - what a matching leaves missing, and the range it predicts there: stated once.
%
% A library part, #included by association.lp, prediction.lp and hypotheses.lp, with no #show
% of its own. A matching is a hypothesis H: association.lp names its one candidate matching
% `matching`; prediction.lp and the decision name the hypotheses of the world model.
% All lengths are integers in millimetres (see geometry.lp).
%
% Input
%   truss(T, Rank)            model truss T; Rank 1 is the lowest on the stem.
%   hypothesis(H, F)          hypothesis (matching) H of family F.
%   assoc(H, D, T)            optional: under H, detection D is model truss T.
%   detection(D, Z, R)        optional: truss detection D, Z above the stem base.
%   window/3, reach/4         from geometry.lp (optional: without them no bound is derived).
%   ranged(H, T)              optional: derive the bounds of missing T under H (prediction.lp
%                             wants them all; association.lp only near negative evidence).
%
% Output
%   found(H, T)               H associates some detection with model truss T.
%   missing(H, T)             H associates no detection with model truss T.
%   range_lo((H, T), V)       one lower bound of the height of missing T under H: its window, or
%                             what a detection matched to a neighbour implies (z(Dk) + reach Lo);
%                             the predicted range starts at the largest of them.
%   range_hi((H, T), V)       one upper bound; the predicted range ends at the smallest.

#defined hypothesis/2.
#defined assoc/3.
#defined detection/3.
#defined window/3.
#defined reach/4.
#defined ranged/2.

found(H, T) :- assoc(H, _, T).
missing(H, T) :- hypothesis(H, _), truss(T, _), not found(H, T).

range_lo((H, T), W) :- ranged(H, T), missing(H, T), window(T, W, _).
range_lo((H, T), Z + L) :-
    ranged(H, T), missing(H, T), assoc(H, D, Tk), reach(Tk, T, L, _), detection(D, Z, _).
range_hi((H, T), W) :- ranged(H, T), missing(H, T), window(T, _, W).
range_hi((H, T), Z + U) :-
    ranged(H, T), missing(H, T), assoc(H, D, Tk), reach(Tk, T, _, U), detection(D, Z, _).
