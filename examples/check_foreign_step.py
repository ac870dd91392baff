"""A STEP file written by another tool, checked against the formula it should follow (Eq. 6-1).

A CAD user revolved the region under the line [1 1 0]-[6 2 0] of Ex. 6-1 about the x axis and
cut away its end beyond x = 5 with a box; build123d 0.12 wrote it (``FILE_TEXT`` below, as written):

    face = Face(Wire(Polyline((1, 0, 0), (1, 1, 0), (6, 2, 0), (6, 0, 0), close=True)))
    part = revolve(face, Axis((0, 0, 0), (1, 0, 0)), 360) - Pos(6, 0, 0) * Box(2, 5, 5)
    export_step(part, "foreign_cone_edited.step")

On the first run the script writes that file into a temporary folder (whole, then renamed) and
every part takes it as ``against``: parasurf reads the user's B-rep instead of building its own.
The cone of Eq. 6-1, Q(t, phi) = [1 + 5t, (1 + t) cos phi, (1 + t) sin phi], survives for t <= 0.8
only: with ``min_coverage=0.75`` it is judged on the samples its trimmed face still carries (about
0.8 of them). The small end disc (the line [1 0 0]-[1 1 0] about x) is untouched, and the face the
cut made is the disc of radius 1.8 at x = 5 (the line [5 0 0]-[5 1.8 0] about x): both are
carried whole. The same check from the command line, for a file of one's own:

    parasurf check PART.py --against FILE.step [--min-coverage 0.75] --json

Errata: none (Ex. 6-1 is right as printed).
"""
import os
import tempfile

import parasurf as ps

#: the file as build123d wrote it (OpenCascade's STEP writer, AP214, millimetres)
FILE_TEXT = """\
ISO-10303-21;
HEADER;
FILE_DESCRIPTION(('Open CASCADE Model'),'2;1');
FILE_NAME('Open CASCADE Shape Model','2026-12-16T19:21:32',('Author'),(
    'Open CASCADE'),'Open CASCADE STEP processor 7.9','build123d',
  'Unknown');
FILE_SCHEMA(('AUTOMOTIVE_DESIGN { 1 0 10303 214 1 1 1 1 }'));
ENDSEC;
DATA;
#1 = APPLICATION_PROTOCOL_DEFINITION('international standard',
  'automotive_design',2000,#2);
#2 = APPLICATION_CONTEXT(
  'core data for automotive mechanical design processes');
#3 = SHAPE_DEFINITION_REPRESENTATION(#4,#10);
#4 = PRODUCT_DEFINITION_SHAPE('','',#5);
#5 = PRODUCT_DEFINITION('design','',#6,#9);
#6 = PRODUCT_DEFINITION_FORMATION('','',#7);
#7 = PRODUCT('COMPOUND','COMPOUND','',(#8));
#8 = PRODUCT_CONTEXT('',#2,'mechanical');
#9 = PRODUCT_DEFINITION_CONTEXT('part definition',#2,'design');
#10 = ADVANCED_BREP_SHAPE_REPRESENTATION('',(#11,#15),#113);
#11 = AXIS2_PLACEMENT_3D('',#12,#13,#14);
#12 = CARTESIAN_POINT('',(0.,0.,0.));
#13 = DIRECTION('',(0.,0.,1.));
#14 = DIRECTION('',(1.,0.,-0.));
#15 = MANIFOLD_SOLID_BREP('',#16);
#16 = CLOSED_SHELL('',(#17,#54,#109));
#17 = ADVANCED_FACE('',(#18),#31,.F.);
#18 = FACE_BOUND('',#19,.T.);
#19 = EDGE_LOOP('',(#20));
#20 = ORIENTED_EDGE('',*,*,#21,.F.);
#21 = EDGE_CURVE('',#22,#22,#24,.T.);
#22 = VERTEX_POINT('',#23);
#23 = CARTESIAN_POINT('',(1.,1.,0.));
#24 = SURFACE_CURVE('',#25,(#30,#42),.PCURVE_S1.);
#25 = CIRCLE('',#26,1.);
#26 = AXIS2_PLACEMENT_3D('',#27,#28,#29);
#27 = CARTESIAN_POINT('',(1.,0.,0.));
#28 = DIRECTION('',(1.,0.,0.));
#29 = DIRECTION('',(-0.,1.,0.));
#30 = PCURVE('',#31,#36);
#31 = PLANE('',#32);
#32 = AXIS2_PLACEMENT_3D('',#33,#34,#35);
#33 = CARTESIAN_POINT('',(1.,0.,0.));
#34 = DIRECTION('',(1.,0.,0.));
#35 = DIRECTION('',(-0.,1.,0.));
#36 = DEFINITIONAL_REPRESENTATION('',(#37),#41);
#37 = CIRCLE('',#38,1.);
#38 = AXIS2_PLACEMENT_2D('',#39,#40);
#39 = CARTESIAN_POINT('',(0.,0.));
#40 = DIRECTION('',(1.,-0.));
#41 = ( GEOMETRIC_REPRESENTATION_CONTEXT(2)
PARAMETRIC_REPRESENTATION_CONTEXT() REPRESENTATION_CONTEXT('2D SPACE',''
  ) );
#42 = PCURVE('',#43,#48);
#43 = CONICAL_SURFACE('',#44,1.,0.19739555985);
#44 = AXIS2_PLACEMENT_3D('',#45,#46,#47);
#45 = CARTESIAN_POINT('',(1.,0.,0.));
#46 = DIRECTION('',(1.,0.,0.));
#47 = DIRECTION('',(-0.,1.,0.));
#48 = DEFINITIONAL_REPRESENTATION('',(#49),#53);
#49 = LINE('',#50,#51);
#50 = CARTESIAN_POINT('',(0.,0.));
#51 = VECTOR('',#52,1.);
#52 = DIRECTION('',(1.,0.));
#53 = ( GEOMETRIC_REPRESENTATION_CONTEXT(2)
PARAMETRIC_REPRESENTATION_CONTEXT() REPRESENTATION_CONTEXT('2D SPACE',''
  ) );
#54 = ADVANCED_FACE('',(#55),#43,.T.);
#55 = FACE_BOUND('',#56,.T.);
#56 = EDGE_LOOP('',(#57,#80,#81,#82));
#57 = ORIENTED_EDGE('',*,*,#58,.F.);
#58 = EDGE_CURVE('',#22,#59,#61,.T.);
#59 = VERTEX_POINT('',#60);
#60 = CARTESIAN_POINT('',(5.,1.8,0.));
#61 = SEAM_CURVE('',#62,(#66,#73),.PCURVE_S1.);
#62 = LINE('',#63,#64);
#63 = CARTESIAN_POINT('',(1.,1.,0.));
#64 = VECTOR('',#65,1.);
#65 = DIRECTION('',(0.980580675691,0.196116135138,0.));
#66 = PCURVE('',#43,#67);
#67 = DEFINITIONAL_REPRESENTATION('',(#68),#72);
#68 = LINE('',#69,#70);
#69 = CARTESIAN_POINT('',(0.,0.));
#70 = VECTOR('',#71,1.);
#71 = DIRECTION('',(0.,1.));
#72 = ( GEOMETRIC_REPRESENTATION_CONTEXT(2)
PARAMETRIC_REPRESENTATION_CONTEXT() REPRESENTATION_CONTEXT('2D SPACE',''
  ) );
#73 = PCURVE('',#43,#74);
#74 = DEFINITIONAL_REPRESENTATION('',(#75),#79);
#75 = LINE('',#76,#77);
#76 = CARTESIAN_POINT('',(6.28318530718,0.));
#77 = VECTOR('',#78,1.);
#78 = DIRECTION('',(0.,1.));
#79 = ( GEOMETRIC_REPRESENTATION_CONTEXT(2)
PARAMETRIC_REPRESENTATION_CONTEXT() REPRESENTATION_CONTEXT('2D SPACE',''
  ) );
#80 = ORIENTED_EDGE('',*,*,#21,.T.);
#81 = ORIENTED_EDGE('',*,*,#58,.T.);
#82 = ORIENTED_EDGE('',*,*,#83,.F.);
#83 = EDGE_CURVE('',#59,#59,#84,.T.);
#84 = SURFACE_CURVE('',#85,(#90,#97),.PCURVE_S1.);
#85 = CIRCLE('',#86,1.8);
#86 = AXIS2_PLACEMENT_3D('',#87,#88,#89);
#87 = CARTESIAN_POINT('',(5.,0.,0.));
#88 = DIRECTION('',(1.,0.,0.));
#89 = DIRECTION('',(-0.,1.,0.));
#90 = PCURVE('',#43,#91);
#91 = DEFINITIONAL_REPRESENTATION('',(#92),#96);
#92 = LINE('',#93,#94);
#93 = CARTESIAN_POINT('',(0.,4.));
#94 = VECTOR('',#95,1.);
#95 = DIRECTION('',(1.,0.));
#96 = ( GEOMETRIC_REPRESENTATION_CONTEXT(2)
PARAMETRIC_REPRESENTATION_CONTEXT() REPRESENTATION_CONTEXT('2D SPACE',''
  ) );
#97 = PCURVE('',#98,#103);
#98 = PLANE('',#99);
#99 = AXIS2_PLACEMENT_3D('',#100,#101,#102);
#100 = CARTESIAN_POINT('',(5.,-2.5,-2.5));
#101 = DIRECTION('',(1.,0.,-0.));
#102 = DIRECTION('',(0.,0.,1.));
#103 = DEFINITIONAL_REPRESENTATION('',(#104),#108);
#104 = CIRCLE('',#105,1.8);
#105 = AXIS2_PLACEMENT_2D('',#106,#107);
#106 = CARTESIAN_POINT('',(2.5,-2.5));
#107 = DIRECTION('',(0.,-1.));
#108 = ( GEOMETRIC_REPRESENTATION_CONTEXT(2)
PARAMETRIC_REPRESENTATION_CONTEXT() REPRESENTATION_CONTEXT('2D SPACE',''
  ) );
#109 = ADVANCED_FACE('',(#110),#98,.T.);
#110 = FACE_BOUND('',#111,.T.);
#111 = EDGE_LOOP('',(#112));
#112 = ORIENTED_EDGE('',*,*,#83,.T.);
#113 = ( GEOMETRIC_REPRESENTATION_CONTEXT(3)
GLOBAL_UNCERTAINTY_ASSIGNED_CONTEXT((#117)) GLOBAL_UNIT_ASSIGNED_CONTEXT
((#114,#115,#116)) REPRESENTATION_CONTEXT('Context #1',
  '3D Context with UNIT and UNCERTAINTY') );
#114 = ( LENGTH_UNIT() NAMED_UNIT(*) SI_UNIT(.MILLI.,.METRE.) );
#115 = ( NAMED_UNIT(*) PLANE_ANGLE_UNIT() SI_UNIT($,.RADIAN.) );
#116 = ( NAMED_UNIT(*) SI_UNIT($,.STERADIAN.) SOLID_ANGLE_UNIT() );
#117 = UNCERTAINTY_MEASURE_WITH_UNIT(LENGTH_MEASURE(1.E-07),#114,
  'distance_accuracy_value','confusion accuracy');
#118 = PRODUCT_RELATED_PRODUCT_CATEGORY('part',$,(#7));
ENDSEC;
END-ISO-10303-21;
"""


def foreign_file() -> str:
    """The user's STEP file, written into the temporary folder when it is not there yet."""
    folder = os.path.join(tempfile.gettempdir(), "parasurf-examples")
    path = os.path.join(folder, "foreign_cone_edited.step")
    if not os.path.isfile(path):
        os.makedirs(folder, exist_ok=True)
        partial = f"{path}.{os.getpid()}.part"
        with open(partial, "w", encoding="ascii") as f:
            f.write(FILE_TEXT)
        os.replace(partial, path)  # whole or not at all: other runs may read it meanwhile
    return path


FILE = foreign_file()

PARTS = [
    ps.Part(
        name="foreign_cone_edited",
        surface=ps.Revolution(ps.Line([1, 1, 0], [6, 2, 0])),
        description="Ex. 6-1's cone as another tool made it, its end cut away: judged on what it still carries",
        equations=("6-1",),
        color=(0.55, 0.62, 0.78),
        samples=(32, 32),
        against=FILE,
        min_coverage=0.75,
    ),
    ps.Part(
        name="foreign_cone_small_end",
        surface=ps.Revolution(ps.Line([1, 0, 0], [1, 1, 0])),
        description="the small end disc of the other tool's cone, untouched by the cut",
        equations=("6-1",),
        color=(0.55, 0.62, 0.78),
        samples=(16, 16),
        against=FILE,
    ),
    ps.Part(
        name="foreign_cone_cut_face",
        surface=ps.Revolution(ps.Line([5, 0, 0], [5, 1.8, 0])),
        description="the face the other tool's cut made: the disc of radius 1.8 at x = 5",
        equations=("6-1",),
        color=(0.55, 0.62, 0.78),
        samples=(16, 16),
        against=FILE,
    ),
]
