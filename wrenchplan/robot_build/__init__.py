"""Building the planned robot model as URDF text: an elastic base chain declared by data
(:mod:`.base_spec`, :mod:`.urdf_compose`), robot URDFs mounted on it, joints locked at a value
(:mod:`.locked`). Everything here takes and returns XML elements or text; files are read in
:mod:`wrenchplan.io.robot_file`."""
