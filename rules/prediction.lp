% prediction.lp - where each truss that a hypothesis leaves missing must be.
%
% Deterministic: one answer set. Run it once for all hypotheses of an association, with their
% associations as facts (assoc/3 is the assign/2 of association.lp, named by hypothesis):
%
%   clingo prediction.lp FACTS.lp
%
% All lengths are integers in millimetres; identifiers may be constants or strings (IRIs).
%
% Input
%   truss(T, Rank)            model truss T; Rank 1 is the lowest on the stem.
%   abs_range(T, Lo, Hi)      height of T's centre above the stem base (a truss without one gets
%                             no predicted range).
%   spacing(T1, T2, Lo, Hi)   optional: T2 is the next truss above T1, z(T2) - z(T1) in [Lo, Hi].
%   tolerance(Tol)            optional, default 0: measurement tolerance that widens every range.
%   detection(D, Z, R)        optional: truss detection D, Z above the stem base.
%   hypothesis(H, F)          hypothesis H of family F.
%   assoc(H, D, T)            optional: under H, detection D is model truss T.
%
% Output
%   predicted(H, T, Lo, Hi)   under H, missing T's centre lies in [Lo, Hi] above the stem base:
%       Lo = max(abs Lo, z(Dk) + gap Lo(Tk, T), z(Dm) - gap Hi(T, Tm)) - Tol
%       Hi = min(abs Hi, z(Dk) + gap Hi(Tk, T), z(Dm) - gap Lo(T, Tm)) + Tol
%     over the trusses Tk below and Tm above T that H associates with detections Dk, Dm
%     (matching.lp: T is missing under H, and the bounds of its range).
%     Lo > Hi marks a hypothesis the model cannot explain; association.lp never proposes one.

#include "geometry.lp".
#include "matching.lp".

ranged(H, T) :- hypothesis(H, _), truss(T, _).

% T's window cut by the range each associated detection implies for T (matching.lp).
predicted(H, T, Lo, Hi) :- missing(H, T), window(T, _, _),
    Lo = #max { V : range_lo((H, T), V) }, Hi = #min { V : range_hi((H, T), V) }.

#show predicted/4.
