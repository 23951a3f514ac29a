% A two-truss plant whose identifiers are IRIs, as the world model hands them over (mm).
truss("https://example.org/plant1#truss1", 1).
truss("https://example.org/plant1#truss2", 2).
abs_range("https://example.org/plant1#truss1", 300, 450).
abs_range("https://example.org/plant1#truss2", 480, 730).
spacing("https://example.org/plant1#truss1", "https://example.org/plant1#truss2", 180, 280).
tolerance(20).
