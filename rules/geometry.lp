% geometry.lp - the plant model as height windows and reaches, shared by association and
% prediction.
%
% A library part: #included by association.lp, prediction.lp and matching.lp, with no #show of
% its own (run alone, clingo prints every atom). All lengths are integers in millimetres; the tolerance is
% added here once, so the including files compare heights without it.
%
% Input
%   truss(T, Rank)            model truss T; Rank 1 is the lowest on the stem.
%   abs_range(T, Lo, Hi)      height of T's centre above the stem base.
%   spacing(T1, T2, Lo, Hi)   optional: T2 is the next truss above T1, z(T2) - z(T1) in [Lo, Hi].
%   tolerance(Tol)            optional, default 0: measurement tolerance that widens every range
%                             (the largest one counts if several are given).
%
% Output
%   tol(Tol)                  the tolerance in use.
%   gap(T1, T2, Lo, Hi)       T2 lies above T1 on the chain of spacings and z(T2) - z(T1) is in
%                             [Lo, Hi], the sums of the spacing bounds from T1 up to T2.
%   linked(T1, T2)            some gap(T1, T2, _, _) exists (T1 below T2).
%   window(T, Lo, Hi)         T's centre lies at heights [Lo, Hi]: abs_range widened by Tol.
%   reach(T1, T2, Lo, Hi)     if T1's centre is at height Z, T2's centre is at [Z + Lo, Z + Hi]:
%                             gap(T1, T2) widened by Tol, or its mirror when T2 is below T1.

#defined spacing/4.
#defined abs_range/3.
#defined tolerance/1.

tol(Tol) :- Tol = #max { X : tolerance(X) ; 0 }.

gap(T1, T2, Lo, Hi) :- spacing(T1, T2, Lo, Hi).
% The rank test keeps grounding finite even if the spacings of a broken model form a cycle.
gap(T1, T3, Lo1 + Lo2, Hi1 + Hi2) :-
    gap(T1, T2, Lo1, Hi1), spacing(T2, T3, Lo2, Hi2), truss(T1, R1), truss(T3, R3), R1 < R3.
linked(T1, T2) :- gap(T1, T2, _, _).

window(T, Lo - Tol, Hi + Tol) :- truss(T, _), abs_range(T, Lo, Hi), tol(Tol).

reach(T1, T2, Lo - Tol, Hi + Tol) :- gap(T1, T2, Lo, Hi), tol(Tol).
reach(T2, T1, -Hi - Tol, -Lo + Tol) :- gap(T1, T2, Lo, Hi), tol(Tol).
