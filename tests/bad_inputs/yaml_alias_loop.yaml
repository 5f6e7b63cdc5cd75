# an alias inside the value it names
name: bulb
object: &o {parts: [*o]}
