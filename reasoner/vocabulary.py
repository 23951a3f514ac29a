"""Vocabulary terms and named-graph IRIs, as typed constants.

A typo in a term fails at import time (AttributeError) instead of minting a new IRI, and a test
checks that every ``hg:`` and ``tom:`` term named here is declared in ``ontology/*.ttl``.
"""

from __future__ import annotations

from pyoxigraph import NamedNode


class Namespace:
    """An IRI namespace whose terms must be listed up front."""

    def __init__(self, base: str, terms: str) -> None:
        self.base = base
        self._terms = frozenset(terms.split())

    def __getattr__(self, name: str) -> NamedNode:
        if name.startswith("_") or name not in self._terms:
            raise AttributeError(f"{name!r} is not a declared term of <{self.base}>")
        return NamedNode(self.base + name)

    def __getitem__(self, name: str) -> NamedNode:
        return self.__getattr__(name)

    def terms(self) -> frozenset[str]:
        """The local names of the declared terms."""
        return self._terms


HG = Namespace(
    "https://w3id.org/hypograph/core#",
    """Object Frame physicallyConnectedTo partOf hasFrame rank
    GeometricConnection source target expressedIn x y z xMin xMax yMin yMax zMin zMax
    radialMin radialMax spread qx qy qz qw
    Skill Capability RegionScan TargetedLook capability executorName parameter
    SkillExecution executes partOfTask forHypothesis forObject event Viewpoint hasViewpoint
    reached sequence LookedRegion lookedAt foundEmpty Camera TrussDetection tomatoCount
    reobserves supersedes imageFile viewpointSet aimedAtDetection
    Task concerns Hypothesis HypothesisFamily inFamily Association detection object Outlier
    Prediction Refutation refutes evidence Conclusion confirms anchoredAt
    Decision ruleFile derivedAtom query status
    Abandonment abandonedBy process reason planner
    incomplete ReasoningBounds maxHypotheses solveTimeout
    scenario episode seed
    RowRun Claim claimsPlant inRun reclaims releasedAt Heartbeat
    PlantModel model sourceFile contentHash
    InstanceRevision instanceOf revisionNumber visitedAt knownTruss records Change Harvest NewTruss
    NoNewTruss checked Lowering offset
    NeighbourEvidence aboutPlant fitsTruss seenIn outlierOf EvidenceIntake""",
)
TOM = Namespace(
    "https://w3id.org/hypograph/tomato#",
    "Plant Stem Truss Leaf LeafDeck tomatoesMin tomatoesMax tomatoRadiusMin tomatoRadiusMax\n"
    "    tomatoSpacingMax loweringPerDayMin loweringPerDayMax trussesSetPerDayMax",
)
SOSA = Namespace(
    "http://www.w3.org/ns/sosa/",
    "Observation Sensor madeBySensor hasFeatureOfInterest hasResult resultTime",
)
PROV = Namespace(
    "http://www.w3.org/ns/prov#",
    """Entity Activity wasDerivedFrom wasGeneratedBy wasInvalidatedBy wasRevisionOf
    wasInformedBy used startedAtTime endedAtTime Agent wasAssociatedWith End qualifiedEnd
    atTime hadActivity wasAttributedTo generatedAtTime""",
)
RDF_TYPE = NamedNode("http://www.w3.org/1999/02/22-rdf-syntax-ns#type")
RDFS_LABEL = NamedNode("http://www.w3.org/2000/01/rdf-schema#label")
RDFS_COMMENT = NamedNode("http://www.w3.org/2000/01/rdf-schema#comment")
XSD_DOUBLE = NamedNode("http://www.w3.org/2001/XMLSchema#double")
XSD_INTEGER = NamedNode("http://www.w3.org/2001/XMLSchema#integer")
XSD_BOOLEAN = NamedNode("http://www.w3.org/2001/XMLSchema#boolean")
XSD_DATETIME = NamedNode("http://www.w3.org/2001/XMLSchema#dateTime")

PREFIXES = {
    "hg": HG.base,
    "tom": TOM.base,
    "sosa": SOSA.base,
    "prov": PROV.base,
    "rdf": "http://www.w3.org/1999/02/22-rdf-syntax-ns#",
    "rdfs": "http://www.w3.org/2000/01/rdf-schema#",
    "xsd": "http://www.w3.org/2001/XMLSchema#",
    "owl": "http://www.w3.org/2002/07/owl#",
}

# --- instance IRIs -------------------------------------------------------------------------
_ROOT = "https://w3id.org/hypograph/"
PLANT_BASE = _ROOT + "plant/"            # + "<plant>/" is the base IRI of a plant model
ROBOT_FRAME = NamedNode(_ROOT + "robot/base")
CAMERA = NamedNode(_ROOT + "robot/camera")
RUN_BASE = _ROOT + "run/"                # tasks, executions, detections, hypotheses
AGENT_BASE = _ROOT + "agent/"            # + "USER@HOST": who runs tasks, by default
SKOLEM_BASE = _ROOT + ".well-known/genid/"  # + "<hash>/<label>": a model's blank nodes, as IRIs

# --- named graphs --------------------------------------------------------------------------
_GRAPH = _ROOT + "graph/"
ONTOLOGY_GRAPH = NamedNode(_GRAPH + "ontology")
SKILLS_GRAPH = NamedNode(_GRAPH + "skills")
HYPOTHESIS_INDEX_GRAPH = NamedNode(_GRAPH + "hypotheses")
GROUND_TRUTH_GRAPH = NamedNode(_GRAPH + "ground-truth")   # simulation only; never read by reasoning
CLAIMS_GRAPH = NamedNode(_GRAPH + "claims")   # row runs: claims and heartbeats of the robots
PLANTS_GRAPH = NamedNode(_GRAPH + "plants")   # each plant's hg:model link(s) to its model graph
OLD_PRIOR_BASE = _GRAPH + "prior/"   # + plant: a model in the layout before model graphs; not read


def plant_base(plant: str) -> str:
    """The base IRI of plant ``plant``: its model's relative IRIs resolve against it."""
    return f"{PLANT_BASE}{plant}/"


def plant_iri(plant: str) -> NamedNode:
    """The IRI of the ``tom:Plant`` node of plant ``plant`` (``:plant`` in its model file)."""
    return NamedNode(plant_base(plant) + "plant")


def plant_name(iri: NamedNode) -> str | None:
    """The name of the plant whose ``tom:Plant`` node is ``iri`` (the inverse of plant_iri)."""
    name = iri.value.removeprefix(PLANT_BASE).removesuffix("/plant")
    return name if plant_iri(name) == iri else None


def model_graph(digest: str) -> NamedNode:
    """The named graph of a plant model as loaded, named by its content hash (sha256, hex).

    Which plant it is the prior knowledge of is said in PLANTS_GRAPH (``<plant> hg:model <graph>``);
    the world model resolves a plant to it (``WorldModel.prior_graph``).
    """
    return NamedNode(f"{_GRAPH}model/{digest}")


def instance_graph(plant: str, revision: int) -> NamedNode:
    """The named graph of revision ``revision`` (1, 2, …) of what plant ``plant`` is known to
    have (its trusses as measured, and what changed); the graph IRI is the revision's IRI."""
    return NamedNode(f"{_GRAPH}instance/{plant}/{revision}")


def localisation_graph(plant: str) -> NamedNode:
    """The named graph holding the plant's pose in the robot frame (from localisation)."""
    return NamedNode(f"{_GRAPH}localisation/{plant}")


def local_name(iri: NamedNode | str) -> str:
    """The part of an IRI after its last ``/`` or ``#`` (``…/plant/p1/truss2`` → ``truss2``)."""
    value = iri.value if isinstance(iri, NamedNode) else iri
    return value.rstrip("/").rsplit("/", 1)[-1].rsplit("#", 1)[-1]
