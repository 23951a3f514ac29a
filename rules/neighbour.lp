% neighbour.lp - which neighbouring plant a detection the worked plant left over belongs to.
%
% In a greenhouse row the camera sees the neighbours' trusses too. After a task, a detection
% that is an outlier of the worked plant is evidence about a neighbour when it fits that
% neighbour's own model, measured in that neighbour's frame: its height above the neighbour's
% stem base in a truss's window, its distance from the neighbour's stem axis in the truss's radial
% range, and the tomatoes of a whole truss (a fragment at the edge of a view places a truss badly,
% so it is handed to nobody). All lengths are integers in millimetres.
%
%   clingo neighbour.lp FACTS.lp
%
% Input
%   final(H)                        H is a hypothesis the task ended with: its conclusion, or
%                                   each one it left open.
%   outlier_in(D, H)                final hypothesis H leaves detection D unmatched.
%   seen_in(D, P, Z, R)             D lies Z above neighbour P's stem base and R from its axis.
%   abs_range(P, T, Lo, Hi)         the window of truss T of P's model (height above its stem base).
%   radial_range(P, T, Lo, Hi)      optional: T's distance from P's stem axis.
%   tomato_range(P, T, Lo, Hi)      optional: T carries Lo..Hi tomatoes.
%   tomatoes(D, N)                  optional: D is a cluster of N tomatoes.
%   tolerance(Tol)                  optional, default 0: widens every length range.
%   tomato_tolerance(K)             optional, default 0: tomatoes a cluster may count beyond Hi.
%
% Output
%   outlier(D)                      D is an outlier of every final hypothesis: no truss of the
%                                   worked plant, whichever hypothesis holds.
%   fits(D, P, T)                   outlier D can be truss T of neighbour P.
%   belongs(D, P)                   D fits trusses of neighbour P and of no other: it is
%                                   evidence about P.
%   ambiguous(D)                    D fits trusses of two neighbours: evidence about neither.
%   unexplained(D)                  D fits no neighbour (a false positive, a fragment, or a plant
%                                   out of view).

#defined final/1.
#defined outlier_in/2.
#defined seen_in/4.
#defined abs_range/4.
#defined radial_range/4.
#defined tomato_range/4.
#defined tomatoes/2.
#defined tolerance/1.
#defined tomato_tolerance/1.

kept(D) :- outlier_in(D, _), final(H), not outlier_in(D, H).
outlier(D) :- outlier_in(D, _), not kept(D).

tol(T) :- T = #max { X : tolerance(X) ; 0 }.
ttol(K) :- K = #max { X : tomato_tolerance(X) ; 0 }.

% D is out of T's window, off T's radial range, or not the tomatoes of a whole truss T.
misfit(D, P, T) :- seen_in(D, P, Z, _), abs_range(P, T, Lo, _), tol(Tol), Z < Lo - Tol.
misfit(D, P, T) :- seen_in(D, P, Z, _), abs_range(P, T, _, Hi), tol(Tol), Z > Hi + Tol.
misfit(D, P, T) :- seen_in(D, P, _, R), radial_range(P, T, Lo, _), tol(Tol), R < Lo - Tol.
misfit(D, P, T) :- seen_in(D, P, _, R), radial_range(P, T, _, Hi), tol(Tol), R > Hi + Tol.
misfit(D, P, T) :- seen_in(D, P, _, _), tomatoes(D, N), tomato_range(P, T, Lo, _), N < Lo.
misfit(D, P, T) :- seen_in(D, P, _, _), tomatoes(D, N), tomato_range(P, T, _, Hi), ttol(K),
                   N > Hi + K.

fits(D, P, T) :- outlier(D), seen_in(D, P, _, _), abs_range(P, T, _, _), not misfit(D, P, T).

fitted(D, P) :- fits(D, P, _).
ambiguous(D) :- fitted(D, P1), fitted(D, P2), P1 < P2.
belongs(D, P) :- fitted(D, P), not ambiguous(D).
unexplained(D) :- outlier(D), not fitted(D, _).

#show outlier/1.
#show fits/3.
#show belongs/2.
#show ambiguous/1.
#show unexplained/1.
