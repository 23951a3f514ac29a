% test_selection.lp - the information-gain planner: of the looks planned, run the one whose
% outcome tells most about the task for the least effort.
%
% The paper's planner (skill_plan.lp) looks at every truss missing under any possible hypothesis,
% lowest first. This one scores each candidate test - a targeted look at the range one hypothesis
% predicts for a missing truss, or at a detection that is weak (a hypothesis localises a truss by
% it) or disputed (one hypothesis matches it, another leaves it out: two complete matchings, say,
% one of them with a neighbour's truss; quality.lp), from one set of viewpoints - by the expected
% reduction of
% uncertainty per unit of cost, and runs the best. Used when planner(infogain) is a fact; with
% planner(paper) (or none) nothing here fires and skill_plan.lp chooses.
%
%   clingo skill_plan.lp test_selection.lp FACTS.lp      (decide.lp includes both)
%
% Uncertainty, with the N possible hypotheses of the family equally probable:
%  - which hypothesis is true: log2 N bits. A test splits the hypotheses into those under which it
%    sees a truss not detected yet (K of them: each predicts a missing truss whose predicted range
%    is centred inside the test's region) and the others (N - K). Its outcome leaves, on average,
%    (K log2 K + (N-K) log2 (N-K)) / N bits: the gain is log2 N minus that. A test that every
%    hypothesis predicts the same outcome for gains nothing here.
%  - where each missing truss is: a required truss missing under H is one bit not known while H
%    may be true; a test that would see it removes that bit with the probability of H, 1/N. A
%    truss matched only to a weak detection is not known either: a look that confirms it removes
%    that bit under each hypothesis that matches it so (and, seeing it under all of them, tells
%    the hypotheses nothing apart). A look at a disputed detection measures it anew, from
%    elsewhere: it splits the hypotheses that match it (K) from those that leave it out, as a
%    look at a missing truss does (a new measurement that supersedes it may fit one no longer).
% The gain is scaled by N and counted in centibits, so that it stays an integer:
%     gain = N lg(N) - K lg(K) - (N-K) lg(N-K) + 100 M,   M = missing required trusses seen,
% and a test C2 beats C when gain(C2) / cost(C2) > gain(C) / cost(C), compared as
% gain(C2) * cost(C) > gain(C) * cost(C2) (integers: keep costs in centiseconds). Ties go to the
% cheaper test, then to the first by term order. Nothing informative left: no test is chosen,
% skill_left does not hold, and the task ends undetermined (task.lp) instead of looking again.
% Beyond 128 possible hypotheses (outside the lg/2 table) the paper's choice is kept.
%
% Input
%   planner(P)                the planner: infogain selects here; paper (or none) in skill_plan.lp.
%   plan(S, H, T)             from skill_plan.lp: a look at missing truss T of H is possible.
%   possible(H), missing(H, T), predicted(H, T, Lo, Hi), required(T): as in skill_plan.lp.
%   look_option(H, T, V, Lo, Hi, Cost)
%                             geometry, from Python: a look at the range H predicts for T, from
%                             viewpoint set V, would report a truss centred at heights [Lo, Hi]
%                             (mm, plant frame: the predicted range widened by the look's
%                             tolerance, within the band its viewpoints cover), at Cost
%                             centiseconds (camera travel from where the camera is, plus a time
%                             per viewpoint).
%   confirm_option(D, V, Cost)
%                             geometry, from Python: a look aimed at detection D from viewpoint
%                             set V costs Cost centiseconds.
%   weak(D), confirmable(D), checked(D)
%                             from quality.lp: D is weak, or weak or disputed (possible
%                             hypotheses disagree on it), and was looked at again.
%   found_in(D, E), region_of(R, E), view_set(R, V)
%                             detection D was made by the look of execution E, whose region R
%                             was seen from viewpoint set V: no confirming look from V again.
%   looked_from(H, T, V)      from hypotheses.lp: a look from V already covered T of H (a look
%                             from one side that saw nothing leaves the other side to try).
%
% Output
%   candidate((S, H, T, V))   a test that may be run: a look at missing T of H (from above,
%                             above(D), only once both sides were looked from in vain),
%   candidate((S, confirm(D), V))  or a look that confirms detection D, weak or disputed.
%   gain(C, G), cost(C, K)    its score: G/K is the uncertainty it removes per unit of cost.
%   chosen((S, H, T, V))      the test to run now: look with S at T of H from viewpoint set V.
%   next(S, H, T), views(V)   the same, as the query machine reads it;
%   confirm(S, D, T, H)       or: look with S at weak detection D, which hypothesis H matches to
%                             truss T (the first such pair by name).
%   score(G, K)               the chosen test's gain and cost (kept in the decision record).
%   skill_left                a test is chosen (with the planner infogain).
%   in_table                  the gain is computed (skill_plan.lp then leaves the choice here).

#defined planner/1.
#defined plan/3.
#defined possible/1.
#defined missing/2.
#defined predicted/4.
#defined required/1.
#defined look_option/6.
#defined looked_from/3.
#defined confirm_option/3.
#defined weak/1.
#defined confirmable/1.
#defined checked/1.
#defined skill/1.
#defined capability/2.
#defined assoc/3.
#defined waiting/0.
#defined found_in/2.
#defined region_of/2.
#defined view_set/2.
#defined looked_at/2.
#defined covers/2.

infogain :- planner(infogain).

candidate((S, H, T, V)) :-
    infogain, plan(S, H, T), look_option(H, T, V, _, _, _), not looked_from(H, T, V),
    not elevated(V).
% Both sides were looked from and H is still possible: neither look saw T's range empty (a leaf in
% the way, or tomatoes there too few to make a truss). Look again from above, over what was in
% the way: the same side from the look's higher camera heights, aimed down at the range. Not at
% a truss the task no longer needs under H (task.lp covers/2: a known truss harvested, a slot for
% a new truss seen empty).
elevated(above(A)) :- look_option(_, _, above(A), _, _, _).
elevated(above(A)) :- confirm_option(_, above(A), _).
candidate((S, H, T, V)) :-
    infogain, skill(S), capability(S, targeted_look), possible(H), missing(H, T), required(T),
    looked_at(H, T), not covers(H, T), look_option(H, T, V, _, _, _), elevated(V),
    not looked_from(H, T, V), not waiting.
target(H, T, Lo, Hi) :- chosen((_, H, T, V)), elevated(V), predicted(H, T, Lo, Hi).
region((S, H, T, V), Lo, Hi) :- candidate((S, H, T, V)), look_option(H, T, V, Lo, Hi, _).
cost((S, H, T, V), K) :- candidate((S, H, T, V)), look_option(H, T, V, _, _, K).

candidate((S, confirm(D), V)) :-
    infogain, skill(S), capability(S, targeted_look), confirmable(D), not checked(D),
    not waiting, confirm_option(D, V, _), not found_from(D, V), not elevated(V).
% the viewpoints that saw D weak would see it so again: a confirming look comes from elsewhere
found_from(D, V) :- found_in(D, E), region_of(R, E), view_set(R, V).
cost((S, confirm(D), V), K) :- candidate((S, confirm(D), V)), confirm_option(D, V, K).

% under H2 the test sees a truss that no detection stands for yet
sees(C, H2, T2) :-
    region(C, Lo, Hi), possible(H2), missing(H2, T2), predicted(H2, T2, L2, U2),
    Lo * 2 <= L2 + U2, L2 + U2 <= Hi * 2.
sees(C, H2) :- sees(C, H2, _).

open(N) :- infogain, N = #count{ H : possible(H) }.
in_table :- open(N), lg(N, _).
split(C, K) :- candidate(C), C = (_, _, _, _), K = #count{ H : sees(C, H) }.
locates(C, M) :- candidate(C), C = (_, _, _, _), M = #count{ H, T : sees(C, H, T), required(T) }.
% a confirmation sees D again under every hypothesis that matches it (and measures it anew: the
% split), and localises its truss where D is weak: one location bit each
split((S, confirm(D), V), K) :-
    candidate((S, confirm(D), V)), K = #count{ H : assoc(H, D, _), possible(H) }.
locates((S, confirm(D), V), M) :-
    candidate((S, confirm(D), V)), M = #count{ H : assoc(H, D, T), possible(H), required(T), weak(D) }.
gain(C, N * LN - K * LK - (N - K) * LR + 100 * M) :-
    split(C, K), locates(C, M), open(N), lg(N, LN), lg(K, LK), lg(N - K, LR).

informative(C) :- gain(C, G), G > 0.
better(C2, C) :-
    informative(C), informative(C2), gain(C, G), gain(C2, G2), cost(C, K), cost(C2, K2),
    G2 * K > G * K2.
better(C2, C) :-
    informative(C), informative(C2), gain(C, G), gain(C2, G2), cost(C, K), cost(C2, K2),
    G2 * K = G * K2, (K2, C2) < (K, C).
chosen(C) :- informative(C), not better(_, C).

next(S, H, T) :- chosen((S, H, T, _)), not plan(_).
views(V) :- chosen((_, _, _, V)), not plan(_).
confirm(S, D, T, H) :-
    chosen((S, confirm(D), _)), assoc(H, D, T), possible(H),
    #false : assoc(H2, D, T2), possible(H2), (T2, H2) < (T, H).
views(V) :- chosen((_, confirm(_), V)).
skill_left :- chosen(_).
score(G, K) :- chosen(C), gain(C, G), cost(C, K).

% lg(N, L): L = round(100 log2 N), centibits; lg(0, 0) stands for 0 log2 0 = 0.
lg(0,0; 1,0; 2,100; 3,158; 4,200; 5,232; 6,258; 7,281; 8,300; 9,317; 10,332; 11,346;
   12,358; 13,370; 14,381; 15,391; 16,400; 17,409; 18,417; 19,425; 20,432; 21,439; 22,446; 23,452;
   24,458; 25,464; 26,470; 27,475; 28,481; 29,486; 30,491; 31,495; 32,500; 33,504; 34,509; 35,513;
   36,517; 37,521; 38,525; 39,529; 40,532; 41,536; 42,539; 43,543; 44,546; 45,549; 46,552; 47,555;
   48,558; 49,561; 50,564; 51,567; 52,570; 53,573; 54,575; 55,578; 56,581; 57,583; 58,586; 59,588;
   60,591; 61,593; 62,595; 63,598; 64,600; 65,602; 66,604; 67,607; 68,609; 69,611; 70,613; 71,615;
   72,617; 73,619; 74,621; 75,623; 76,625; 77,627; 78,629; 79,630; 80,632; 81,634; 82,636; 83,638;
   84,639; 85,641; 86,643; 87,644; 88,646; 89,648; 90,649; 91,651; 92,652; 93,654; 94,655; 95,657;
   96,658; 97,660; 98,661; 99,663; 100,664; 101,666; 102,667; 103,669; 104,670; 105,671; 106,673; 107,674;
   108,675; 109,677; 110,678; 111,679; 112,681; 113,682; 114,683; 115,685; 116,686; 117,687; 118,688; 119,689;
   120,691; 121,692; 122,693; 123,694; 124,695; 125,697; 126,698; 127,699; 128,700).

#show candidate/1.
#show gain/2.
#show cost/2.
#show chosen/1.
#show next/3.
#show views/1.
#show confirm/4.
#show score/2.
