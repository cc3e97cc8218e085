#set mesh.elements=3
#set damping.beta=0
element: von_karman_beam
boundary: clamped-clamped
