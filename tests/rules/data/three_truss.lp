% The plant of ontology/plants/three_truss.ttl as the association sees it (mm),
% written by tools/plant_facts.py: edit the model and run it, never this file.
tolerance(20).
tomato_tolerance(2).
truss(truss1,1).
abs_range(truss1,300,450).
radial_range(truss1,40,120).
tomato_range(truss1,6,10).
truss(truss2,2).
abs_range(truss2,480,720).
radial_range(truss2,40,120).
tomato_range(truss2,6,10).
truss(truss3,3).
abs_range(truss3,660,980).
radial_range(truss3,40,120).
tomato_range(truss3,6,10).
spacing(truss1,truss2,180,280).
spacing(truss2,truss3,180,280).
