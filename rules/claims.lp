% claims.lp - several robots on one row: who works which plant, from the claims in the world model.
%
% A robot appends a claim on a plant (a fresh IRI, never overwritten), waits out the settle time
% and reads every claim back; the winner follows from the claims alone, so every reader that
% sees the same claims agrees on it, and two robots racing for a plant never both work it.
% A winner whose robot stopped (no sign of life within the liveness timeout) before its plant was
% finished may be reclaimed: a reclaim is a new claim naming the stale one, and the reclaims of
% one claim compete as the first claims did.
%
%   clingo claims.lp FACTS.lp
%
% Input
%   plant(P, N)        plant P is the N-th of the row (0, 1, ...).
%   finished(P)        optional: a task of this run on P ended done or undetermined.
%   claim(C, P, R, K)  optional: claim C on plant P by robot R; K its rank among all claims of
%                      the run, earliest first (by time, then by IRI: select_claims.rq).
%   reclaims(C, S)     optional: claim C takes over the stale claim S.
%   released(C)        optional: C's robot gave it up unworked; it counts for nothing.
%   age(R, A)          optional: robot R's latest sign of life (heartbeat or claim) is A ms old
%                      (by the reader's clock).
%   stale_after(T)     the liveness timeout, ms: a robot silent for longer has stopped.
%   me(R)              the robot reading (optional: a reader that only watches the row).
%   start(S)           optional: the row position this robot prefers to start from (default 0).
%
% Output
%   holder(P, C)       C is the winning claim on P.
%   stale(C)           C holds an unfinished plant and its robot has stopped.
%   won(P)             this robot holds unfinished P: it works it.
%   next(P)            the plant this robot should claim next: the first (from its start,
%                      going round the row) that is unfinished and not held by a live robot.
%   reclaim(P, C)      the next plant is held by the stale claim C: claim it as a reclaim of C.
%   wait               nothing to claim, but plants are unfinished (held by live robots).
%   row_done           every plant is finished.

#defined finished/1.
#defined claim/4.
#defined reclaims/2.
#defined released/1.
#defined age/2.
#defined me/1.
#defined start/1.

% the claims that compete with each other: the first claims on a plant, or the reclaims of one claim
counted(C) :- claim(C, _, _, _), not released(C).
rival(C, P, first) :- counted(C), claim(C, P, _, _), not reclaims(C, _).
rival(C, P, S) :- counted(C), claim(C, P, _, _), reclaims(C, S).
beaten(C) :- rival(C, P, G), rival(B, P, G), claim(C, _, _, K), claim(B, _, _, L), L < K.
winner(C) :- rival(C, _, first), not beaten(C).
winner(C) :- rival(C, _, S), winner(S), not beaten(C).
superseded(S) :- winner(C), reclaims(C, S).
holder(P, C) :- winner(C), claim(C, P, _, _), not superseded(C).

stopped(R) :- age(R, A), stale_after(T), A > T.
stale(C) :- holder(P, C), claim(C, P, R, _), stopped(R), not finished(P).
held(P) :- holder(P, C), not stale(C).

won(P) :- holder(P, C), claim(C, P, R, _), me(R), not finished(P).

% the next plant: the first open one from this robot's start, going round the row
open(P) :- plant(P, _), not finished(P), not held(P).
first_position(S) :- start(S).
first_position(0) :- not start(_).
plants(M) :- M = #count { P : plant(P, _) }.
distance(P, (N - S + M) \ M) :- open(P), plant(P, N), first_position(S), plants(M).
nearer(P) :- distance(P, D), distance(_, E), E < D.
next(P) :- me(_), distance(P, _), not nearer(P).
reclaim(P, C) :- next(P), holder(P, C), stale(C).

unfinished :- plant(P, _), not finished(P).
wait :- me(_), unfinished, not next(_).
row_done :- not unfinished.

#show holder/2.
#show stale/1.
#show won/1.
#show next/1.
#show reclaim/2.
#show wait/0.
#show row_done/0.
