% geometry.lp - the vertical relations of the plant model, shared by association and prediction.
%
% A library part: it is #included by association.lp and prediction.lp and has no #show of its
% own (run alone, clingo prints every atom). All lengths are integers in millimetres.
%
% Input
%   truss(T, Rank)            model truss T; Rank 1 is the lowest on the stem.
%   spacing(T1, T2, Lo, Hi)   optional: T2 is the next truss above T1, z(T2) - z(T1) in [Lo, Hi].
%   tolerance(Tol)            optional, default 0: measurement tolerance that widens every range
%                             (the largest one counts if several are given).
%
% Output
%   tol(Tol)                  the tolerance in use.
%   gap(T1, T2, Lo, Hi)       T2 lies above T1 on the chain of spacings and z(T2) - z(T1) is in
%                             [Lo, Hi]: the sums of the spacing bounds from T1 up to T2.
%   linked(T1, T2)            some gap(T1, T2, _, _) exists.

#defined spacing/4.
#defined tolerance/1.

tol(Tol) :- Tol = #max { X : tolerance(X) ; 0 }.

gap(T1, T2, Lo, Hi) :- spacing(T1, T2, Lo, Hi).
% The rank test keeps grounding finite even if the spacings of a broken model form a cycle.
gap(T1, T3, Lo1 + Lo2, Hi1 + Hi2) :-
    gap(T1, T2, Lo1, Hi1), spacing(T2, T3, Lo2, Hi2), truss(T1, R1), truss(T3, R3), R1 < R3.

linked(T1, T2) :- gap(T1, T2, _, _).
