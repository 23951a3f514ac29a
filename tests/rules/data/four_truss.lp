% The plant of ontology/plants/four_truss.ttl as the association sees it (mm),
% written by tools/plant_facts.py: edit the model and run it, never this file.
tolerance(20).
tomato_tolerance(2).
truss(truss1,1).
abs_range(truss1,250,380).
radial_range(truss1,40,120).
tomato_range(truss1,6,10).
truss(truss2,2).
abs_range(truss2,410,620).
radial_range(truss2,40,120).
tomato_range(truss2,6,10).
truss(truss3,3).
abs_range(truss3,570,850).
radial_range(truss3,40,120).
tomato_range(truss3,6,10).
truss(truss4,4).
abs_range(truss4,730,1080).
radial_range(truss4,40,120).
tomato_range(truss4,6,10).
spacing(truss1,truss2,160,240).
spacing(truss2,truss3,160,240).
spacing(truss3,truss4,160,240).
