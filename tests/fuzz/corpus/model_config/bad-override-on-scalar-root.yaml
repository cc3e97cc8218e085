#set mesh.elements=0
42
