% coherence.lp - is a plant model coherent: do its height windows and spacings leave every truss
% a height it can take?
%
% The check `hypograph validate` (and every load) runs on a plant model, before any detection.
% The association narrows each truss's window by the others' windows (association.lp: the
% heights at which a detection can be that truss, span/3); run on the model alone, with no
% detection, that narrowing must leave every truss a non-empty window, or no matching of any
% detections could ever place the whole plant. Deterministic: one answer set.
%
%   clingo coherence.lp FACTS.lp
%
% All lengths are integers in millimetres; identifiers may be constants (t1) or strings (IRIs).
%
% Input
%   truss(T, Rank)            model truss T; Rank 1 is the lowest on the stem.
%   abs_range(T, Lo, Hi)      height of T's centre above the stem base.
%   spacing(T1, T2, Lo, Hi)   optional: T2 is the next truss above T1, z(T2) - z(T1) in [Lo, Hi].
%   tolerance(Tol)            optional, default 0: widens every range (validation gives none:
%                             the model itself must be coherent).
%
% Output
%   narrowed(T, Lo, Hi)       T's window cut by every other truss T2 it is linked to: the heights
%                             of T from which T2 still reaches its own window (association.lp's
%                             span/3, the same narrowing). Lo > Hi when nothing is left.
%   empty_window(T)           narrowed(T, Lo, Hi) with Lo > Hi: T can take no height at all.
%   incoherent(T, T1, Lo, Hi) why: T1 lies below T on the chain of spacings, z(T) - z(T1) is in
%                             [Lo, Hi] (gap/4 of geometry.lp, the sum of the spacings from T1 up
%                             to T), and no height in T's window is Lo..Hi above any height in
%                             T1's window.
%   coherent                  no truss has an empty window and no pair is incoherent.
%
% Semantics
%   - With the spacings forming a chain (each truss at most one spacing to the next rank, as the
%     shapes demand), the windows and spacings are consistent exactly when every pair of linked
%     trusses is (incoherent/4 names each pair that is not); then every narrowed window is
%     the set of heights T takes in some placement of the whole plant, and non-empty.

#include "geometry.lp".

narrowed(T, Lo, Hi) :- window(T, _, _),
    Lo = #max { W : window(T, W, _) ; W - U, T2 : reach(T, T2, _, U), window(T2, W, _) },
    Hi = #min { W : window(T, _, W) ; W - L, T2 : reach(T, T2, L, _), window(T2, _, W) }.

empty_window(T) :- narrowed(T, Lo, Hi), Lo > Hi.

% T's lowest height is above the highest height T1 can reach, or T's highest below the lowest.
incoherent(T, T1, Lo, Hi) :- gap(T1, T, Lo, Hi), reach(T1, T, _, U),
    window(T, A, _), window(T1, _, D), A > D + U.
incoherent(T, T1, Lo, Hi) :- gap(T1, T, Lo, Hi), reach(T1, T, L, _),
    window(T, _, B), window(T1, C, _), B < C + L.

broken :- empty_window(_).
broken :- incoherent(_, _, _, _).
coherent :- not broken.

#show narrowed/3.
#show empty_window/1.
#show incoherent/4.
#show coherent/0.
