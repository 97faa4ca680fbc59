<robot name="t"><link name="a">
