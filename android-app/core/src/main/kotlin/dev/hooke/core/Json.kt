package dev.hooke.core

/**
 * A small JSON reader (RFC 8259 values: objects, arrays, strings, numbers, true/false/null),
 * enough for the paper's tables, so that :core needs no library beyond the Kotlin stdlib.
 *
 * Objects become `Map<String, Any?>` (insertion order kept), arrays `List<Any?>`, numbers
 * `Double`, strings `String`, booleans `Boolean`, null `null`.
 */
object Json {
    /**
     * Parses one JSON value.
     *
     * @throws IllegalArgumentException naming the offset of the first malformed character.
     */
    fun parse(text: String): Any? {
        val r = Reader(text)
        val value = r.value()
        r.skipSpace()
        r.require(r.at == text.length) { "trailing characters" }
        return value
    }

    private class Reader(val s: String) {
        var at = 0

        fun require(ok: Boolean, what: () -> String) {
            if (!ok) throw IllegalArgumentException("JSON at offset $at: ${what()}")
        }

        fun skipSpace() {
            while (at < s.length && s[at] in " \t\r\n") at++
        }

        fun value(): Any? {
            skipSpace()
            require(at < s.length) { "unexpected end" }
            return when (val c = s[at]) {
                '{' -> obj()
                '[' -> array()
                '"' -> string()
                't' -> literal("true", true)
                'f' -> literal("false", false)
                'n' -> literal("null", null)
                else -> {
                    require(c == '-' || c.isDigit()) { "unexpected '$c'" }
                    number()
                }
            }
        }

        fun literal(word: String, v: Any?): Any? {
            require(s.startsWith(word, at)) { "expected $word" }
            at += word.length
            return v
        }

        fun obj(): Map<String, Any?> {
            val out = LinkedHashMap<String, Any?>()
            at++ // {
            skipSpace()
            if (at < s.length && s[at] == '}') return out.also { at++ }
            while (true) {
                skipSpace()
                require(at < s.length && s[at] == '"') { "expected a key" }
                val key = string()
                skipSpace()
                require(at < s.length && s[at] == ':') { "expected ':'" }
                at++
                out[key] = value()
                skipSpace()
                require(at < s.length) { "unexpected end in object" }
                when (s[at++]) {
                    ',' -> continue
                    '}' -> return out
                    else -> { at--; require(false) { "expected ',' or '}'" } }
                }
            }
        }

        fun array(): List<Any?> {
            val out = ArrayList<Any?>()
            at++ // [
            skipSpace()
            if (at < s.length && s[at] == ']') return out.also { at++ }
            while (true) {
                out.add(value())
                skipSpace()
                require(at < s.length) { "unexpected end in array" }
                when (s[at++]) {
                    ',' -> continue
                    ']' -> return out
                    else -> { at--; require(false) { "expected ',' or ']'" } }
                }
            }
        }

        fun string(): String {
            val sb = StringBuilder()
            at++ // "
            while (true) {
                require(at < s.length) { "unterminated string" }
                val c = s[at++]
                when {
                    c == '"' -> return sb.toString()
                    c == '\\' -> {
                        require(at < s.length) { "unterminated escape" }
                        when (val e = s[at++]) {
                            '"', '\\', '/' -> sb.append(e)
                            'b' -> sb.append('\b')
                            'f' -> sb.append('\u000C')
                            'n' -> sb.append('\n')
                            'r' -> sb.append('\r')
                            't' -> sb.append('\t')
                            'u' -> {
                                require(at + 4 <= s.length) { "short \\u escape" }
                                val code = s.substring(at, at + 4).toIntOrNull(16)
                                require(code != null) { "bad \\u escape" }
                                sb.append(code!!.toChar())
                                at += 4
                            }
                            else -> { at--; require(false) { "bad escape '\\$e'" } }
                        }
                    }
                    else -> {
                        require(c >= ' ') { "control character in string" }
                        sb.append(c)
                    }
                }
            }
        }

        fun number(): Double {
            val start = at
            if (s[at] == '-') at++
            while (at < s.length && (s[at].isDigit() || s[at] in ".eE+-")) at++
            val text = s.substring(start, at)
            val v = text.toDoubleOrNull()
            at = start
            require(v != null && v.isFinite()) { "bad number '$text'" }
            at += text.length
            return v!!
        }
    }
}
